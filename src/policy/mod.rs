//! The decision rules.
