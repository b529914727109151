//! What the arm benchmarks share: the shipped pitcher scene at its nominal pose, where the
//! tables are simulated.

use std::path::{Path, PathBuf};
use wrt::model::tables::TablesConfig;
use wrt::world::Scene;
use wrt::wrt::Library;

/// A file of the repository.
pub fn repo(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

/// config/tables.toml, the pitcher on the table of config/scene.toml at its nominal pose, and
/// the pitcher's WRT library.
pub fn shipped_pitcher() -> (TablesConfig, Scene, Library) {
    let tables: TablesConfig = wrt::config::load_toml(&repo("config/tables.toml")).unwrap();
    let library = Library::load(&repo("config/wrts/pitcher.toml")).unwrap();
    let scene = Scene::shipped("pitcher").unwrap();
    (tables, scene, library)
}
