//! A minimal XML writer: elements with attributes, escaped values, comments made safe, and
//! numbers written so that they read back exactly.

use std::fmt::Write as _;

/// Deepest indentation written (deeper elements are written at this indentation, so that a
/// very deep link tree cannot make the output grow with the square of its depth).
const MAX_INDENT: usize = 32;

/// An XML document being written, with two-space indentation.
pub(crate) struct Xml {
    out: String,
    depth: usize,
}

impl Xml {
    pub(crate) fn new() -> Self {
        Self {
            out: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
            depth: 0,
        }
    }

    fn indent(&mut self) {
        for _ in 0..self.depth.min(MAX_INDENT) {
            self.out.push_str("  ");
        }
    }

    fn tag(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.indent();
        self.out.push('<');
        self.out.push_str(name);
        for (key, value) in attrs {
            self.out.push(' ');
            self.out.push_str(key);
            self.out.push_str("=\"");
            escape_into(&mut self.out, value);
            self.out.push('"');
        }
    }

    /// `<name a="…">`, then deeper.
    pub(crate) fn open(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.tag(name, attrs);
        self.out.push_str(">\n");
        self.depth += 1;
    }

    /// `<name a="…"/>`.
    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.tag(name, attrs);
        self.out.push_str("/>\n");
    }

    /// `</name>`, one level up.
    pub(crate) fn close(&mut self, name: &str) {
        self.depth = self.depth.saturating_sub(1);
        self.indent();
        self.out.push_str("</");
        self.out.push_str(name);
        self.out.push_str(">\n");
    }

    /// `<!-- text -->`, with `--` (not allowed in a comment) broken up.
    pub(crate) fn comment(&mut self, text: &str) {
        self.indent();
        self.out.push_str("<!-- ");
        self.out.push_str(&comment_safe(text));
        self.out.push_str(" -->\n");
    }

    pub(crate) fn finish(self) -> String {
        self.out
    }
}

/// Escapes `&`, `<`, `>`, `"` and `'` (and the whitespace an attribute value would normalise).
fn escape_into(out: &mut String, s: &str) {
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
}

/// `text` with every `--` broken up and no trailing `-`, so it can sit inside `<!-- -->`.
pub(crate) fn comment_safe(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c == '-' && out.ends_with('-') {
            out.push(' ');
        }
        out.push(c);
    }
    if out.ends_with('-') {
        out.push(' ');
    }
    out
}

/// A number that reads back exactly (shortest round-trip form): plain decimals for
/// 10⁻⁴ ≤ |x| < 10¹⁵ and zero, exponent form otherwise (`1e-7`, not `0.0000001`).
pub(crate) fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".to_owned()
    } else if (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Numbers separated by single spaces.
pub(crate) fn nums(xs: &[f64]) -> String {
    let mut s = String::new();
    for (i, x) in xs.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{}", num(*x));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        for x in [
            0.00381,
            -0.004953,
            1e-7,
            2.735e-07,
            177.928865,
            1e300,
            -3.5e-310,
            0.1 + 0.2,
        ] {
            let s = num(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            assert!(s.len() < 30, "{s}");
        }
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(nums(&[1.0, 0.5]), "1 0.5");
    }

    #[test]
    fn attributes_and_comments_are_escaped() {
        let mut x = Xml::new();
        x.comment("a -- b ---");
        x.empty("a", &[("name", "x\"<&>'\n".to_owned())]);
        let s = x.finish();
        assert!(s.contains("<!-- a - - b - - -  -->"), "{s}");
        assert!(
            s.contains("name=\"x&quot;&lt;&amp;&gt;&apos;&#10;\""),
            "{s}"
        );
        let doc = roxmltree::Document::parse(&s).unwrap();
        assert_eq!(doc.root_element().attribute("name"), Some("x\"<&>'\n"));
    }
}
