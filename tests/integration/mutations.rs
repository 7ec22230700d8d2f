//! Deterministic mutation test over the shipped hand and scenario files (issue "Hardening"):
//! truncations, byte flips, numeric attributes and values replaced by NaN, inf, huge, tiny,
//! subnormal and empty values, and oversized names. Every mutant must either be refused with
//! an error or load and then build, tick and step with finite outputs — never panic.
//!
//! `SINEW_MUTATIONS=N` sets the mutants per file (default 100); the ignored test
//! `many_mutations_never_panic` runs 2 000 per file.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use sinew_scenario::scenario::Scenario;
use sinew_scenario::{ClosedLoop, LoopOptions};
use sinew_sim::PlantOptions;
use sinew_urdf::Hand;

fn hands_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands")
}

/// Every `.urdf` and `.toml` file below `hands/`.
fn shipped_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("urdf" | "toml")
            ) {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&hands_dir(), &mut out);
    out
}

/// SplitMix64: a deterministic stream of mutation choices.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Byte ranges of the numbers in `text` (a digit run with sign, point and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit()
            && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_')
        {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len()
                && (b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                j += 1;
            }
            out.push((start, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

const ODD_VALUES: [&str; 12] = [
    "NaN", "nan", "inf", "-inf", "1e308", "-1e308", "1e-308", "5e-324", "", "0", "-1", "1e-154",
];

/// Mutant `k` of `text`.
fn mutate(text: &str, s: &mut Stream) -> String {
    let mut bytes = text.as_bytes().to_vec();
    match s.below(4) {
        0 => {
            bytes.truncate(s.below(bytes.len()));
        }
        1 => {
            for _ in 0..1 + s.below(3) {
                let i = s.below(bytes.len());
                bytes[i] ^= 1 << s.below(8);
            }
        }
        2 => {
            let nums = numbers(text);
            if let Some(&(a, b)) = nums.get(s.below(nums.len())) {
                let v = ODD_VALUES[s.below(ODD_VALUES.len())];
                return format!("{}{v}{}", &text[..a], &text[b..]);
            }
        }
        _ => {
            // An oversized name: the first `name="…"` at or after a random point.
            let mut from = s.below(text.len());
            while !text.is_char_boundary(from) {
                from -= 1;
            }
            if let Some(i) = text[from..].find("name=\"").map(|i| i + from + 6)
                && let Some(j) = text[i..].find('"').map(|j| j + i)
            {
                let long = "n".repeat(70_000 + s.below(1000));
                return format!("{}{long}{}", &text[..i], &text[j..]);
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Loads `text` as a hand and, if it loads, closes the loop on it for a few ticks.
fn exercise_hand(text: &str) {
    let Ok(hand) = Hand::from_str(text, "mutant.urdf") else {
        return;
    };
    let options = LoopOptions::default();
    let Ok(mut cl) = ClosedLoop::for_hand(&hand, &PlantOptions::default(), &options) else {
        return;
    };
    let targets = cl.range_targets(0.3);
    for (i, q) in targets.iter().enumerate() {
        cl.set_position(i, q).unwrap();
    }
    for _ in 0..20 {
        if cl.tick().is_err() {
            return;
        }
        for c in cl.commands() {
            assert!(c.x_d().iter().all(|x| x.is_finite()), "non-finite command");
        }
    }
}

/// Loads `text` as a scenario next to the shipped one and, if it loads, runs it briefly.
fn exercise_scenario(text: &str, dir: &Path) {
    let Ok(mut s) = Scenario::from_str(text, "mutant.toml", dir, "mutant") else {
        return;
    };
    s.set_duration(s.duration_s().min(0.02)).unwrap();
    s.truncate_runs(2);
    for i in 0..s.runs().len() {
        if let Ok(trace) = sinew_scenario::run::run(&s, i, &mut |_| {}) {
            for f in &trace.fingers {
                assert!(
                    f.samples
                        .iter()
                        .all(|x| x.x_d.iter().all(|v| v.is_finite()))
                );
            }
            let _ = sinew_scenario::report::summary(s.name(), &[trace]);
        }
    }
}

fn run_mutations(per_file: usize) {
    let mut failures = Vec::new();
    for path in shipped_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let is_hand = path.extension().and_then(|e| e.to_str()) == Some("urdf");
        let dir = path.parent().unwrap().to_path_buf();
        let mut s = Stream(0x5EED ^ text.len() as u64);
        for k in 0..per_file {
            let mutant = mutate(&text, &mut s);
            let outcome = catch_unwind(AssertUnwindSafe(|| {
                if is_hand {
                    exercise_hand(&mutant);
                } else {
                    exercise_scenario(&mutant, &dir);
                }
            }));
            if outcome.is_err() {
                failures.push(format!("{} mutant {k}", path.display()));
            }
        }
    }
    assert!(failures.is_empty(), "mutants that panicked: {failures:#?}");
}

#[test]
fn mutated_hand_and_scenario_files_never_panic() {
    let per_file = std::env::var("SINEW_MUTATIONS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    run_mutations(per_file);
}

#[test]
#[ignore = "long: 2 000 mutants per shipped file (cargo test --release -p sinew-tests -- --ignored many_mutations)"]
fn many_mutations_never_panic() {
    run_mutations(2_000);
}

#[test]
fn the_mutator_changes_the_text() {
    let text = std::fs::read_to_string(hands_dir().join("examples/planar_2dof.urdf")).unwrap();
    let mut s = Stream(1);
    let changed = (0..50).filter(|_| mutate(&text, &mut s) != text).count();
    assert!(changed >= 45, "only {changed} of 50 mutants differ");
    assert!(numbers("a=\"0.01 -2e-3\" b1=\"x\"").len() == 2);
}
