//! The configuration files shipped in `config/`, embedded so that the command line works from
//! any folder; each command takes a path to override them.

use std::path::Path;
use wrt::model::tables::TablesConfig;
use wrt::world::{SceneConfig, Table};

const SCENE: &str = include_str!("../../../config/scene.toml");
const TABLES: &str = include_str!("../../../config/tables.toml");

/// `path`, or the embedded file `name` with text `text`.
fn load<T: serde::de::DeserializeOwned>(
    path: Option<&Path>,
    text: &str,
    name: &str,
) -> wrt::Result<T> {
    match path {
        Some(p) => wrt::config::load_toml(p),
        None => wrt::config::parse_toml(text, &format!("{name} (built in)")),
    }
}

/// The scene of `path`, or the shipped `config/scene.toml`.
pub fn scene_config(path: Option<&Path>) -> wrt::Result<SceneConfig> {
    load(path, SCENE, "config/scene.toml")
}

/// The shipped scene's table.
pub fn table() -> wrt::Result<Table> {
    Table::try_from(scene_config(None)?.table)
}

/// The table parameters of `path`, or the shipped `config/tables.toml`, checked.
pub fn tables_config(path: Option<&Path>) -> wrt::Result<TablesConfig> {
    let cfg: TablesConfig = load(path, TABLES, "config/tables.toml")?;
    cfg.validate()?;
    Ok(cfg)
}
