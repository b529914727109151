//! The configuration files a command reads by default: the shipped `config/...` paths, found as
//! [`wrt::shipped`] says (the user's `WRT_CONFIG_DIR` or `--config-dir`, the working directory,
//! else the copy built in), so every command works from any folder and once installed. Each
//! command takes an explicit path to override them.

use std::path::{Path, PathBuf};
use wrt::model::tables::TablesConfig;
use wrt::world::SceneConfig;
use wrt::wrt::Library;

/// `explicit`, or the shipped path `default`.
pub fn path_or<'a>(explicit: Option<&'a Path>, default: &'static str) -> &'a Path {
    explicit.unwrap_or(Path::new(default))
}

/// The name errors and reports give the file `path` is read from.
pub fn origin(path: &Path) -> String {
    wrt::shipped::locate(path).origin()
}

/// The scene of `path`, or the shipped `config/scene.toml`.
pub fn scene_config(path: Option<&Path>) -> wrt::Result<SceneConfig> {
    wrt::config::load_toml(path_or(path, wrt::shipped::SCENE))
}

/// The table parameters of `path`, or the shipped `config/tables.toml`, checked.
pub fn tables_config(path: Option<&Path>) -> wrt::Result<TablesConfig> {
    let cfg: TablesConfig = wrt::config::load_toml(path_or(path, wrt::shipped::TABLES))?;
    cfg.validate()?;
    Ok(cfg)
}

/// The WRT library of `path`, or `object`'s shipped `config/wrts/<object>.toml`, and the name
/// of the file it was read from.
pub fn wrt_library(path: Option<&Path>, object: &str) -> wrt::Result<(Library, String)> {
    let default: PathBuf =
        wrt::shipped::wrt_library_path(Path::new(wrt::shipped::WRTS_DIR), object);
    let source = wrt::shipped::locate(path.unwrap_or(&default));
    let origin = source.origin();
    Ok((Library::parse(&source.read()?, &origin)?, origin))
}
