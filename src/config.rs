//! Reading configuration files: one place that turns a path into a typed value or an error that
//! names the file and the field.

use crate::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Reads and parses a TOML file; a path under `config/` is found as
/// [`shipped::locate`](crate::shipped::locate) says (the user's `WRT_CONFIG_DIR`, the working
/// directory, else the copy built in), so the shipped defaults work from any directory.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) when the file cannot be read,
/// [`ErrorKind::Parse`](crate::ErrorKind::Parse) naming the file, the line and the key when it is
/// not valid TOML or does not match the expected structure (unknown fields included).
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let source = crate::shipped::locate(path);
    parse_toml(&source.read()?, &source.origin())
}

/// Parses TOML text; `origin` names it in errors (a path, or a description).
///
/// # Errors
/// As [`load_toml`].
pub fn parse_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::parse(origin, e.to_string().trim_end()))
}
