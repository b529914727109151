//! Reading configuration files: one place that turns a path into a typed value or an error that
//! names the file and the field.

use crate::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Reads and parses a TOML file.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) when the file cannot be read,
/// [`ErrorKind::Parse`](crate::ErrorKind::Parse) naming the file, the line and the key when it is
/// not valid TOML or does not match the expected structure (unknown fields included).
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path.display(), e))?;
    parse_toml(&text, &path.display().to_string())
}

/// Parses TOML text; `origin` names it in errors (a path, or a description).
///
/// # Errors
/// As [`load_toml`].
pub fn parse_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::parse(origin, e.to_string().trim_end()))
}
