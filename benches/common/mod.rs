//! What the arm benchmarks share: the shipped pitcher scene at the tables' reference pose.

use std::path::{Path, PathBuf};
use wrt::model::tables::TablesConfig;
use wrt::world::{Object, Scene, SceneConfig, Table};
use wrt::wrt::WrtLibrary;

/// A file of the repository.
pub fn repo(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

/// config/tables.toml, the pitcher on the table of config/scene.toml at the tables' reference
/// pose, and the pitcher's WRT library.
pub fn shipped_pitcher() -> (TablesConfig, Scene, WrtLibrary) {
    let tables: TablesConfig = wrt::config::load_toml(&repo("config/tables.toml")).unwrap();
    let scene_cfg: SceneConfig = wrt::config::load_toml(&repo("config/scene.toml")).unwrap();
    let library = WrtLibrary::load(&repo("config/wrts/pitcher.toml")).unwrap();
    let scene = Scene::new(
        Table::try_from(scene_cfg.table).unwrap(),
        Object::load("pitcher").unwrap(),
        tables.reference,
    )
    .unwrap();
    (tables, scene, library)
}
