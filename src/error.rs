//! The crate's one error type.
//!
//! Callers match on [`ErrorKind`], a flat, stable list of what went wrong; the details (which
//! file, which field, which value) live in a private representation and reach the user through
//! `Display`. Keeping the detailed variants private lets them grow without breaking callers,
//! the same way `std::io::Error` does.

use std::fmt;

/// What went wrong, without the details. Stable: match on this.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A configuration value (grid, prior, parameter) is out of its allowed range.
    InvalidConfig,
    /// An observation (or a likelihood value computed from one) is NaN or infinite.
    NonFiniteObservation,
    /// The observation has probability zero under every state the belief gives mass to.
    ImpossibleObservation,
    /// A belief, likelihood or table does not match the grid it is used with.
    ShapeMismatch,
    /// A file could not be read or written.
    Io,
    /// A file was read but its contents could not be parsed.
    Parse,
    /// A robot model (URDF) parsed but does not describe a usable kinematic tree.
    InvalidModel,
    /// No joint configuration reaches the requested pose within tolerance.
    Unreachable,
    /// A triangle mesh is empty, non-finite, not watertight, inconsistently oriented or inside out.
    InvalidMesh,
    /// An object name is neither a shipped object nor an existing file.
    UnknownObject,
    /// A picture could not be drawn (an undrawable shape, an empty scene, a backend failure).
    Render,
    /// Automatic grasp generation found nothing: no graspable face pair, or no candidate survived.
    NoCandidate,
    /// A trajectory for the guarded-move simulator is malformed (no via-points, a NaN pose).
    InvalidTrajectory,
    /// Retracing an executed path back to its start would make a new contact.
    TraceBackBlocked,
    /// A step-wise controller was called out of order (an outcome with no pending decision).
    OutOfOrder,
    /// Shard outputs given to a merge do not fit together: another seed, config or object, a
    /// missing or duplicated shard or trial, another shard count.
    ShardMismatch,
}

/// The crate's error: an [`ErrorKind`] plus a message naming what was wrong.
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct Error(Box<Repr>);

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub(crate) enum Repr {
    #[error("invalid configuration: {field}: {reason}")]
    InvalidConfig { field: String, reason: String },
    #[error("non-finite observation: {what} is {value}")]
    NonFiniteObservation { what: String, value: f64 },
    #[error(
        "impossible observation: the likelihood is zero on every cell with mass \
         ({support} cells); the belief was left unchanged"
    )]
    ImpossibleObservation { support: usize },
    #[error("shape mismatch: {what}: expected {expected}, got {got}")]
    ShapeMismatch {
        what: String,
        expected: usize,
        got: usize,
    },
    // The cause is in the message and deliberately not a `source()`: chain printers (anyhow's
    // `{:#}`, `Debug`) would print it a second time, and `{}` alone must still tell the reason.
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: {reason}")]
    Parse { path: String, reason: String },
    #[error("{origin}: invalid robot model: {reason}")]
    InvalidModel { origin: String, reason: String },
    #[error("unreachable: {what}")]
    Unreachable { what: String },
    #[error("{source_name}: invalid mesh: {reason}")]
    InvalidMesh { source_name: String, reason: String },
    #[error("unknown object {name:?}: not a shipped object ({known}) and no such file")]
    UnknownObject { name: String, known: String },
    #[error("render: {reason}")]
    Render { reason: String },
    #[error("object {object:?}: no information grasp: {reason}")]
    NoCandidate { object: String, reason: String },
    #[error("invalid trajectory: {field}: {reason}")]
    InvalidTrajectory { field: String, reason: String },
    #[error("trace back blocked: {what}")]
    TraceBackBlocked { what: String },
    #[error("out of order: {what}")]
    OutOfOrder { what: String },
    #[error("{path}: shard mismatch: {reason}")]
    ShardMismatch { path: String, reason: String },
}

impl Error {
    /// What went wrong, for matching.
    pub fn kind(&self) -> ErrorKind {
        match *self.0 {
            Repr::InvalidConfig { .. } => ErrorKind::InvalidConfig,
            Repr::NonFiniteObservation { .. } => ErrorKind::NonFiniteObservation,
            Repr::ImpossibleObservation { .. } => ErrorKind::ImpossibleObservation,
            Repr::ShapeMismatch { .. } => ErrorKind::ShapeMismatch,
            Repr::Io { .. } => ErrorKind::Io,
            Repr::Parse { .. } => ErrorKind::Parse,
            Repr::InvalidModel { .. } => ErrorKind::InvalidModel,
            Repr::Unreachable { .. } => ErrorKind::Unreachable,
            Repr::InvalidMesh { .. } => ErrorKind::InvalidMesh,
            Repr::UnknownObject { .. } => ErrorKind::UnknownObject,
            Repr::Render { .. } => ErrorKind::Render,
            Repr::NoCandidate { .. } => ErrorKind::NoCandidate,
            Repr::InvalidTrajectory { .. } => ErrorKind::InvalidTrajectory,
            Repr::TraceBackBlocked { .. } => ErrorKind::TraceBackBlocked,
            Repr::OutOfOrder { .. } => ErrorKind::OutOfOrder,
            Repr::ShardMismatch { .. } => ErrorKind::ShardMismatch,
        }
    }

    pub(crate) fn invalid_config(field: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::InvalidConfig {
            field: field.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn non_finite(what: impl Into<String>, value: f64) -> Self {
        Repr::NonFiniteObservation {
            what: what.into(),
            value,
        }
        .into()
    }

    pub(crate) fn impossible_observation(support: usize) -> Self {
        Repr::ImpossibleObservation { support }.into()
    }

    pub(crate) fn shape_mismatch(what: impl Into<String>, expected: usize, got: usize) -> Self {
        Repr::ShapeMismatch {
            what: what.into(),
            expected,
            got,
        }
        .into()
    }

    pub(crate) fn io(path: impl fmt::Display, source: std::io::Error) -> Self {
        Repr::Io {
            path: path.to_string(),
            cause: source,
        }
        .into()
    }

    pub(crate) fn parse(path: impl fmt::Display, reason: impl fmt::Display) -> Self {
        Repr::Parse {
            path: path.to_string(),
            reason: reason.to_string(),
        }
        .into()
    }
}

impl Error {
    pub(crate) fn invalid_model(origin: impl fmt::Display, reason: impl fmt::Display) -> Self {
        Repr::InvalidModel {
            origin: origin.to_string(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn unreachable(what: impl fmt::Display) -> Self {
        Repr::Unreachable {
            what: what.to_string(),
        }
        .into()
    }

    pub(crate) fn invalid_mesh(source_name: impl fmt::Display, reason: impl fmt::Display) -> Self {
        Repr::InvalidMesh {
            source_name: source_name.to_string(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn unknown_object(name: impl Into<String>, known: &[&str]) -> Self {
        Repr::UnknownObject {
            name: name.into(),
            known: known.join(", "),
        }
        .into()
    }

    pub(crate) fn render(reason: impl fmt::Display) -> Self {
        Repr::Render {
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn no_candidate(object: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::NoCandidate {
            object: object.into(),
            reason: reason.to_string(),
        }
        .into()
    }
}

impl Error {
    pub(crate) fn invalid_trajectory(field: impl Into<String>, reason: impl fmt::Display) -> Self {
        Repr::InvalidTrajectory {
            field: field.into(),
            reason: reason.to_string(),
        }
        .into()
    }

    pub(crate) fn trace_back_blocked(what: impl fmt::Display) -> Self {
        Repr::TraceBackBlocked {
            what: what.to_string(),
        }
        .into()
    }
}

impl Error {
    pub(crate) fn out_of_order(what: impl fmt::Display) -> Self {
        Repr::OutOfOrder {
            what: what.to_string(),
        }
        .into()
    }
}

impl Error {
    pub(crate) fn shard_mismatch(path: impl fmt::Display, reason: impl fmt::Display) -> Self {
        Repr::ShardMismatch {
            path: path.to_string(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_io_error_tells_its_reason_once_however_it_is_printed() {
        let cause = std::fs::read("/nonexistent/x.toml").unwrap_err();
        let e = Error::io("/nonexistent/x.toml", cause);
        assert_eq!(e.kind(), ErrorKind::Io);
        let shown = e.to_string();
        assert!(shown.starts_with("/nonexistent/x.toml: "), "{shown}");
        // `{:#}` of anyhow and the `Debug` of a returned error walk the source chain.
        let mut chain = shown.clone();
        let mut next = std::error::Error::source(&e);
        while let Some(s) = next {
            chain.push_str(&format!(": {s}"));
            next = s.source();
        }
        assert_eq!(chain.matches("(os error 2)").count(), 1, "{chain}");
    }
}
