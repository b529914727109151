//! The bag module's one error type.
//!
//! Same shape as the core crate's `wrt::Error`: callers match on the flat [`ErrorKind`]; the
//! details (which file, which topic, which type) live in a private representation and reach the
//! user through `Display`. When the node glue's own error type lands in `wrt_nodes`, these
//! variants move into it.

use std::fmt;
use std::path::Path;

/// What went wrong, without the details. Stable: match on this.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A file or folder could not be read or written.
    Io,
    /// The MCAP library refused a record or could not read a file.
    Mcap,
    /// No `.msg` definition is known for a message type (or one of its nested types).
    UnknownType,
    /// A `.msg` definition, a type name, a topic name or a parameter is malformed.
    Invalid,
    /// A YAML file (parameters, metadata) could not be parsed or written.
    Yaml,
    /// The writer was used after it failed or finished, or with a topic it does not have.
    State,
    /// The DDS layer refused to create an entity.
    Dds,
}

/// The bag module's error: an [`ErrorKind`] plus a message naming what was wrong.
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct Error(Box<Repr>);

/// The bag module's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub(crate) enum Repr {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: MCAP: {source}")]
    Mcap {
        path: String,
        #[source]
        source: mcap::McapError,
    },
    #[error("no .msg definition for {type_name}{context}")]
    UnknownType { type_name: String, context: String },
    #[error("{what}: {reason}")]
    Invalid { what: String, reason: String },
    #[error("{path}: YAML: {reason}")]
    Yaml { path: String, reason: String },
    #[error("bag writer: {reason}")]
    State { reason: String },
    #[error("DDS: {what}: {reason}")]
    Dds { what: String, reason: String },
}

impl Error {
    /// What went wrong, for matching.
    pub fn kind(&self) -> ErrorKind {
        match *self.0 {
            Repr::Io { .. } => ErrorKind::Io,
            Repr::Mcap { .. } => ErrorKind::Mcap,
            Repr::UnknownType { .. } => ErrorKind::UnknownType,
            Repr::Invalid { .. } => ErrorKind::Invalid,
            Repr::Yaml { .. } => ErrorKind::Yaml,
            Repr::State { .. } => ErrorKind::State,
            Repr::Dds { .. } => ErrorKind::Dds,
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Error(Box::new(Repr::Io {
            path: path.display().to_string(),
            source,
        }))
    }

    pub(crate) fn mcap(path: &Path, source: mcap::McapError) -> Self {
        Error(Box::new(Repr::Mcap {
            path: path.display().to_string(),
            source,
        }))
    }

    /// `context` is appended as is, e.g. ` (nested in sensor_msgs/msg/JointState)`.
    pub(crate) fn unknown_type(type_name: impl Into<String>, context: impl Into<String>) -> Self {
        Error(Box::new(Repr::UnknownType {
            type_name: type_name.into(),
            context: context.into(),
        }))
    }

    pub(crate) fn invalid(what: impl Into<String>, reason: impl fmt::Display) -> Self {
        Error(Box::new(Repr::Invalid {
            what: what.into(),
            reason: reason.to_string(),
        }))
    }

    pub(crate) fn yaml(path: impl Into<String>, reason: impl fmt::Display) -> Self {
        Error(Box::new(Repr::Yaml {
            path: path.into(),
            reason: reason.to_string(),
        }))
    }

    pub(crate) fn state(reason: impl fmt::Display) -> Self {
        Error(Box::new(Repr::State {
            reason: reason.to_string(),
        }))
    }

    pub(crate) fn dds(what: impl Into<String>, reason: impl fmt::Display) -> Self {
        Error(Box::new(Repr::Dds {
            what: what.into(),
            reason: reason.to_string(),
        }))
    }
}
