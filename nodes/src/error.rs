//! The crate's one error type, in the style of the core library's: a stable [`ErrorKind`] to
//! match on, the details (which argument, which file, which parameter, which topic) in the
//! message. The node glue, the estimator and the bag recorder all return it.

use std::fmt;
use std::path::Path;

/// What went wrong, without the details. Stable: match on this.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A command-line argument (`--ros-args` and what follows) is malformed or unknown.
    Args,
    /// A params file could not be read or does not have the ROS 2 layout.
    ParamsFile,
    /// A parameter is undeclared, of the wrong type, out of its range, or read-only.
    Parameter,
    /// `ROS_DOMAIN_ID` is not a domain id.
    DomainId,
    /// A name (node, namespace, topic) is not a valid ROS 2 name.
    Name,
    /// The ROS 2 middleware refused to create an entity (participant, node, topic, endpoint,
    /// raw reader) or a signal handler could not be installed.
    Ros,
    /// SROS2: the enclave's files are missing under `ROS_SECURITY_STRATEGY=Enforce`, or DDS
    /// Security refused them (an expired or foreign certificate, a bad signature, ...).
    Security,
    /// The core library refused the models or their configuration.
    Model,
    /// A file or folder could not be read or written.
    Io,
    /// The MCAP library refused a record or could not read a file.
    Mcap,
    /// No `.msg` definition is known for a message type (or one of its nested types).
    UnknownType,
    /// A `.msg` definition, a type name, a message's bytes, a bag folder or the bag writer's
    /// options are malformed.
    Invalid,
    /// A bag's YAML (metadata, offered QoS) could not be parsed or written.
    Yaml,
    /// The bag writer was used after it failed or finished, or with a topic it does not have.
    State,
    /// A recorded message does not decode as its topic's type.
    Decode,
    /// A bag lacks a topic that replay needs, or has it with another type.
    MissingTopic,
}

/// The crate's error: an [`ErrorKind`] plus a message naming what was wrong.
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct Error(Box<Repr>);

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
enum Repr {
    #[error("argument {arg:?}: {reason}")]
    Args { arg: String, reason: String },
    #[error("params file {path}: {reason}")]
    ParamsFile { path: String, reason: String },
    #[error("parameter {name:?}: {reason}")]
    Parameter { name: String, reason: String },
    #[error("ROS_DOMAIN_ID={value:?}: {reason}")]
    DomainId { value: String, reason: String },
    #[error("name {name:?}: {reason}")]
    Name { name: String, reason: String },
    #[error("{what}: {reason}")]
    Ros { what: String, reason: String },
    #[error("SROS2 {what}: {reason}")]
    Security { what: String, reason: String },
    // Each cause is in the message and deliberately not a `source()`: chain printers (anyhow's
    // `{:#}`, `Debug`) would print it a second time, and `{}` alone must still tell the reason.
    #[error("{what}: {cause}")]
    Model { what: String, cause: wrt::Error },
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: MCAP: {cause}")]
    Mcap {
        path: String,
        cause: mcap::McapError,
    },
    #[error("no .msg definition for {type_name}{context}")]
    UnknownType { type_name: String, context: String },
    #[error("{what}: {reason}")]
    Invalid { what: String, reason: String },
    #[error("{path}: YAML: {reason}")]
    Yaml { path: String, reason: String },
    #[error("bag writer: {reason}")]
    State { reason: String },
    #[error(
        "{path}: message #{sequence} on {topic} (log time {log_time} ns) does not decode: {reason}"
    )]
    Decode {
        path: String,
        topic: String,
        sequence: u32,
        log_time: u64,
        reason: String,
    },
    #[error("{path}: {reason}")]
    MissingTopic { path: String, reason: String },
}

impl Error {
    /// What went wrong, for matching.
    pub fn kind(&self) -> ErrorKind {
        match *self.0 {
            Repr::Args { .. } => ErrorKind::Args,
            Repr::ParamsFile { .. } => ErrorKind::ParamsFile,
            Repr::Parameter { .. } => ErrorKind::Parameter,
            Repr::DomainId { .. } => ErrorKind::DomainId,
            Repr::Name { .. } => ErrorKind::Name,
            Repr::Ros { .. } => ErrorKind::Ros,
            Repr::Security { .. } => ErrorKind::Security,
            Repr::Model { .. } => ErrorKind::Model,
            Repr::Io { .. } => ErrorKind::Io,
            Repr::Mcap { .. } => ErrorKind::Mcap,
            Repr::UnknownType { .. } => ErrorKind::UnknownType,
            Repr::Invalid { .. } => ErrorKind::Invalid,
            Repr::Yaml { .. } => ErrorKind::Yaml,
            Repr::State { .. } => ErrorKind::State,
            Repr::Decode { .. } => ErrorKind::Decode,
            Repr::MissingTopic { .. } => ErrorKind::MissingTopic,
        }
    }

    pub(crate) fn args(arg: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::Args {
            arg: arg.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn params_file(path: impl fmt::Display, reason: impl fmt::Display) -> Self {
        Repr::ParamsFile {
            path: path.to_string(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn parameter(name: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::Parameter {
            name: name.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn domain_id(value: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::DomainId {
            value: value.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn name(name: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::Name {
            name: name.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn security(what: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::Security {
            what: what.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn ros(what: impl Into<String>, reason: impl fmt::Debug) -> Self {
        Repr::Ros {
            what: what.into(),
            reason: format!("{reason:?}"),
        }
        .into()
    }

    pub(crate) fn model(what: impl Into<String>, source: wrt::Error) -> Self {
        Repr::Model {
            what: what.into(),
            cause: source,
        }
        .into()
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Repr::Io {
            path: path.display().to_string(),
            cause: source,
        }
        .into()
    }

    pub(crate) fn mcap(path: &Path, source: mcap::McapError) -> Self {
        Repr::Mcap {
            path: path.display().to_string(),
            cause: source,
        }
        .into()
    }

    /// `context` is appended as is, e.g. ` (nested in sensor_msgs/msg/JointState)`.
    pub(crate) fn unknown_type(type_name: impl Into<String>, context: impl Into<String>) -> Self {
        Repr::UnknownType {
            type_name: type_name.into(),
            context: context.into(),
        }
        .into()
    }

    pub(crate) fn invalid(what: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::Invalid {
            what: what.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn yaml(path: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::Yaml {
            path: path.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn state(reason: impl fmt::Display) -> Self {
        Repr::State {
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn decode(
        path: &Path,
        topic: impl Into<String>,
        sequence: u32,
        log_time: u64,
        reason: impl fmt::Display,
    ) -> Self {
        Repr::Decode {
            path: path.display().to_string(),
            topic: topic.into(),
            sequence,
            log_time,
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn missing_topic(path: &Path, reason: impl fmt::Display) -> Self {
        Repr::MissingTopic {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
        .into()
    }
}

impl From<Repr> for Error {
    fn from(repr: Repr) -> Self {
        Error(Box::new(repr))
    }
}
