//! The parsed text of one hand file and the list of problems found in it so far.

use roxmltree::{Attribute, Document, Node};

use crate::{LoadError, Location, Problem};

/// The tendon-annotation namespace.
pub const SINEW_NS: &str = "urn:sinew:tendon:1";

/// A parsed document with its source name, and the problems collected while reading it.
pub(crate) struct Source<'a, 'input> {
    pub(crate) file: &'a str,
    pub(crate) doc: &'a Document<'input>,
    pub(crate) problems: Vec<LoadError>,
    /// Byte offset of the start of every line (after `\n`, `\r\n` or a lone `\r`), so that
    /// a position costs a binary search instead of a scan from the start of the text.
    line_starts: Vec<usize>,
    /// `chars_at[k]`: the characters in the first `k · CHAR_STRIDE` bytes, so that a column
    /// costs at most one stride of counting instead of a scan from the start of its line
    /// (quadratic on a file of many elements on one line).
    chars_at: Vec<usize>,
}

/// Bytes between two entries of [`Source::chars_at`].
const CHAR_STRIDE: usize = 128;

/// Whether byte `b` starts a UTF-8 character (is not a continuation byte): counting these
/// counts the characters of any byte range of valid UTF-8, boundaries or not.
fn starts_char(b: u8) -> bool {
    (b & 0xC0) != 0x80
}

/// The character counts at every multiple of [`CHAR_STRIDE`] bytes of `text`.
fn char_checkpoints(text: &str) -> Vec<usize> {
    let mut out = Vec::with_capacity(text.len() / CHAR_STRIDE + 1);
    let mut count = 0;
    out.push(0);
    for chunk in text.as_bytes().chunks(CHAR_STRIDE) {
        count += chunk.iter().filter(|&&b| starts_char(b)).count();
        out.push(count);
    }
    out
}

/// The byte offsets at which lines start in `text`: 0, then after every `\n`, `\r\n` or lone
/// `\r` (CR-only files, from old Mac editors, are lines too).
fn line_starts(text: &str) -> Vec<usize> {
    let bytes = text.as_bytes();
    let mut starts = vec![0];
    for (i, &b) in bytes.iter().enumerate() {
        let lone_cr = b == b'\r' && bytes.get(i + 1) != Some(&b'\n');
        if b == b'\n' || lone_cr {
            starts.push(i + 1);
        }
    }
    starts
}

impl<'a, 'input> Source<'a, 'input> {
    pub(crate) fn new(file: &'a str, doc: &'a Document<'input>) -> Self {
        Self {
            file,
            doc,
            problems: Vec::new(),
            line_starts: line_starts(doc.input_text()),
            chars_at: char_checkpoints(doc.input_text()),
        }
    }

    /// The characters before byte offset `pos` (at most one stride counted).
    fn chars_before(&self, pos: usize) -> usize {
        let bytes = self.doc.input_text().as_bytes();
        let pos = pos.min(bytes.len());
        let k = pos / CHAR_STRIDE;
        let tail = &bytes[k * CHAR_STRIDE..pos];
        self.chars_at[k] + tail.iter().filter(|&&b| starts_char(b)).count()
    }

    /// The 1-based (line, column) of byte offset `pos`, the column counted in characters.
    fn position(&self, pos: usize) -> (u32, u32) {
        let text = self.doc.input_text();
        let pos = pos.min(text.len());
        let line = self.line_starts.partition_point(|&s| s <= pos).max(1);
        let start = self.line_starts[line - 1];
        let column = self.chars_before(pos) - self.chars_before(start);
        (
            u32::try_from(line).unwrap_or(u32::MAX),
            u32::try_from(column + 1).unwrap_or(u32::MAX),
        )
    }

    /// The location of byte offset `pos`.
    pub(crate) fn at(&self, pos: usize) -> Location {
        let (line, column) = self.position(pos);
        Location {
            file: self.file.to_owned(),
            line,
            column,
        }
    }

    /// The location of a node's start.
    pub(crate) fn node(&self, node: Node<'_, '_>) -> Location {
        self.at(node.range().start)
    }

    /// The location of an attribute's start.
    pub(crate) fn attr(&self, attr: &Attribute<'_, '_>) -> Location {
        self.at(attr.range().start)
    }

    /// The 1-based line of a node.
    pub(crate) fn line(&self, node: Node<'_, '_>) -> u32 {
        self.position(node.range().start).0
    }

    /// Records a problem.
    pub(crate) fn report(&mut self, location: Location, problem: Problem) {
        self.problems.push(LoadError { location, problem });
    }
}

/// Whether `node` is an element in the sinew namespace.
pub(crate) fn is_sinew(node: Node<'_, '_>) -> bool {
    node.is_element() && node.tag_name().namespace() == Some(SINEW_NS)
}

/// An element's name as shown in messages: `sinew:x` for annotations, the plain name else.
pub(crate) fn display_name(node: Node<'_, '_>) -> String {
    if is_sinew(node) {
        format!("sinew:{}", node.tag_name().name())
    } else {
        node.tag_name().name().to_owned()
    }
}
