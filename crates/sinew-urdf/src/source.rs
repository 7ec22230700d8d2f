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
}

impl<'a, 'input> Source<'a, 'input> {
    pub(crate) fn new(file: &'a str, doc: &'a Document<'input>) -> Self {
        Self {
            file,
            doc,
            problems: Vec::new(),
        }
    }

    /// The location of byte offset `pos`.
    pub(crate) fn at(&self, pos: usize) -> Location {
        let p = self.doc.text_pos_at(pos);
        Location {
            file: self.file.to_owned(),
            line: p.row,
            column: p.col,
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
        self.doc.text_pos_at(node.range().start).row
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
