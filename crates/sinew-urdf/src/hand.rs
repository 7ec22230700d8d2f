//! The hand: the URDF model plus one validated [`Finger`] per `<sinew:finger>`.

use std::path::Path;

use roxmltree::{Document, Node};

use crate::source::Source;
use crate::{Finger, HandError, Problem, annotations, kinematics};

/// Longest name (of a link, joint, finger or tendon) a hand file may use, characters.
pub const MAX_NAME_LEN: usize = 256;

/// A hand loaded from one annotated URDF file: the kinematic model as parsed by urdf-rs and
/// one validated tendon model per finger.
#[derive(Debug, Clone)]
pub struct Hand {
    robot: urdf_rs::Robot,
    fingers: Vec<Finger>,
    source: String,
}

impl Hand {
    /// Reads and validates the hand file at `path`.
    ///
    /// # Errors
    /// [`HandError::Io`] when the file cannot be read as UTF-8 text (or is not a regular file,
    /// or is over [`crate::MAX_FILE_BYTES`]), otherwise
    /// [`HandError::Invalid`] listing every problem found, as in [`Hand::from_str`].
    pub fn from_file(path: impl AsRef<Path>) -> Result<Hand, HandError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        match crate::text_file::read_text_file(path) {
            Ok(text) => Self::from_str(&text, &name),
            Err(source) => Err(HandError::Io { path: name, source }),
        }
    }

    /// Validates the hand description `text`; `source_name` is the file name used in error
    /// locations.
    ///
    /// Parses the text twice: the kinematics with urdf-rs, the annotations (and the checks
    /// urdf-rs does not make) with roxmltree, which keeps positions. Never panics.
    ///
    /// # Errors
    /// [`HandError::Invalid`] with every problem found, sorted by position.
    #[allow(clippy::should_implement_trait)] // two arguments: not `FromStr`
    pub fn from_str(text: &str, source_name: &str) -> Result<Hand, HandError> {
        let doc = match Document::parse(text) {
            Ok(doc) => doc,
            Err(e) => {
                let pos = e.pos();
                return Err(HandError::Invalid {
                    problems: vec![crate::LoadError {
                        location: crate::Location {
                            file: source_name.to_owned(),
                            line: pos.row,
                            column: pos.col,
                        },
                        problem: Problem::MalformedXml {
                            message: e.to_string(),
                        },
                    }],
                });
            }
        };
        let mut src = Source::new(source_name, &doc);
        for node in doc.descendants().filter(|n| n.is_element()) {
            for attr in node.attributes() {
                // `joints` lists names; every other of these attributes is one name.
                let len = attr
                    .value()
                    .split_whitespace()
                    .map(|n| n.chars().count())
                    .max()
                    .unwrap_or(0)
                    .max(if attr.name() == "joints" {
                        0
                    } else {
                        attr.value().chars().count()
                    });
                if matches!(attr.name(), "name" | "joint" | "link" | "joints") && len > MAX_NAME_LEN
                {
                    src.report(
                        src.attr(&attr),
                        Problem::NameTooLong {
                            attribute: attr.name().to_owned(),
                            len,
                            max: MAX_NAME_LEN,
                        },
                    );
                }
            }
        }
        let root = doc.root_element();
        let fingers = if is_robot(root) {
            let joints = kinematics::check(&mut src, root);
            crate::plausibility::check(&mut src, root);
            annotations::read_fingers(&mut src, root, &joints)
        } else {
            src.report(
                src.node(root),
                Problem::NotARobot {
                    found: root.tag_name().name().to_owned(),
                },
            );
            Vec::new()
        };
        // urdf-rs recurses per nesting level (and overflows the stack on absurd nesting):
        // refuse such input before handing it over.
        let robot = if let Some(node) = first_too_deep(&doc) {
            src.report(src.node(node), Problem::TooDeep { limit: MAX_DEPTH });
            None
        } else {
            match urdf_rs::read_from_string(text) {
                Ok(robot) => Some(robot),
                Err(e) => {
                    src.report(
                        src.node(root),
                        Problem::Urdf {
                            message: one_line(&e.to_string()),
                        },
                    );
                    None
                }
            }
        };
        let mut problems = src.problems;
        match robot {
            Some(robot) if problems.is_empty() => Ok(Hand {
                robot,
                fingers,
                source: source_name.to_owned(),
            }),
            _ => {
                problems.sort_by(|a, b| {
                    (a.location.line, a.location.column).cmp(&(b.location.line, b.location.column))
                });
                Err(HandError::Invalid { problems })
            }
        }
    }

    /// The robot name from `<robot name="…">`.
    pub fn name(&self) -> &str {
        &self.robot.name
    }

    /// The kinematic and inertial model as parsed by urdf-rs.
    pub fn robot(&self) -> &urdf_rs::Robot {
        &self.robot
    }

    /// The fingers, in document order.
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }

    /// The finger called `name`.
    pub fn finger(&self, name: &str) -> Option<&Finger> {
        self.fingers.iter().find(|f| f.name() == name)
    }

    /// The source name the hand was loaded from (the path for [`Hand::from_file`]).
    pub fn source(&self) -> &str {
        &self.source
    }
}

/// Deepest element nesting accepted (a URDF needs about 5 levels).
pub const MAX_DEPTH: usize = 128;

/// The first element nested deeper than [`MAX_DEPTH`], found without recursion: a stack of
/// the byte ends of the open ancestors, walked in document order.
fn first_too_deep<'a, 'input>(doc: &'a Document<'input>) -> Option<Node<'a, 'input>> {
    let mut open: Vec<usize> = Vec::new();
    for node in doc.root().descendants().filter(Node::is_element) {
        let range = node.range();
        while open.last().is_some_and(|&end| end <= range.start) {
            open.pop();
        }
        open.push(range.end);
        if open.len() > MAX_DEPTH {
            return Some(node);
        }
    }
    None
}

fn is_robot(node: Node<'_, '_>) -> bool {
    node.tag_name().name() == "robot"
}

/// Collapses a multi-line message into one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
