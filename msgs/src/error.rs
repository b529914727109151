//! The crate's one error type.
//!
//! Callers match on [`ErrorKind`]; the details (which file, which line, which field) live in a
//! private representation and reach the user through `Display`, the same way `std::io::Error`
//! keeps its details private so they can grow without breaking callers.

use std::fmt;

/// What went wrong, without the details. Stable: match on this.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A `.msg` / `.srv` text could not be parsed.
    Parse,
    /// CDR bytes could not be decoded, or a value could not be encoded.
    Cdr,
}

/// The crate's error: an [`ErrorKind`] plus a message naming what was wrong.
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct Error(Box<Repr>);

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub(crate) enum Repr {
    #[error("{file}:{line}: {reason}")]
    Parse {
        file: String,
        line: usize,
        reason: String,
    },
    #[error("CDR {what}: {reason}")]
    Cdr { what: String, reason: String },
}

impl Error {
    /// What went wrong, for matching.
    pub fn kind(&self) -> ErrorKind {
        match *self.0 {
            Repr::Parse { .. } => ErrorKind::Parse,
            Repr::Cdr { .. } => ErrorKind::Cdr,
        }
    }

    /// `file` is the interface's name (`pkg/msg/Type`), `line` counts from 1.
    pub(crate) fn parse(file: impl Into<String>, line: usize, reason: impl fmt::Display) -> Self {
        Error(Box::new(Repr::Parse {
            file: file.into(),
            line,
            reason: reason.to_string(),
        }))
    }

    /// `what` names the type or operation, e.g. `decoding std_msgs/msg/Header`.
    #[allow(dead_code)] // the build script shares this file and never encodes CDR
    pub(crate) fn cdr(what: impl Into<String>, reason: impl fmt::Display) -> Self {
        Error(Box::new(Repr::Cdr {
            what: what.into(),
            reason: reason.to_string(),
        }))
    }
}
