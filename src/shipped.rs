//! The files the project ships, compiled in, and where a configuration path is read from.
//!
//! The shipped configuration (`config/*.toml`, the WRT libraries `config/wrts/*.toml`), object
//! definitions (`assets/objects/`) and robot model (`assets/urdf/`) are embedded in every binary,
//! so that the command line and the nodes work from any working directory and after
//! `cargo install`. This module is the one place that lists them.
//!
//! A configuration path that starts with `config/` (the shipped spelling, as in every default)
//! is looked up, first found wins:
//!
//! 1. in the folder named by the environment variable [`CONFIG_DIR_VAR`] (`WRT_CONFIG_DIR`), with
//!    the `config/` prefix taken off (`$WRT_CONFIG_DIR/wrts/box.toml`), for a user's own
//!    configuration; a file the folder lacks falls through to the next steps;
//! 2. as a file relative to the working directory (a checkout of the repository, or a user's
//!    own `config/` folder);
//! 3. as the shipped copy built into the binary.
//!
//! Any other path (absolute, `./config/...`, elsewhere) is a plain file path.
//!
//! ```
//! use std::path::Path;
//! use wrt::shipped::{Source, locate};
//! // Built in, or the repository's own file when run from a checkout: the same text.
//! let scene = locate(Path::new("config/scene.toml"));
//! assert!(matches!(scene, Source::BuiltIn { .. } | Source::File(_)));
//! assert_eq!(locate(Path::new("/etc/x.toml")), Source::File("/etc/x.toml".into()));
//! ```

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// The environment variable naming a folder of the user's own configuration files, laid out as
/// the shipped `config/` folder (`scene.toml`, `wrts/box.toml`, ...).
pub const CONFIG_DIR_VAR: &str = "WRT_CONFIG_DIR";

/// The folder the shipped configuration paths start with.
pub const CONFIG_PREFIX: &str = "config";

/// The shipped configuration files, by their path in the repository.
const CONFIGS: &[(&str, &str)] = &[
    ("config/demo.toml", include_str!("../config/demo.toml")),
    (
        "config/experiment.toml",
        include_str!("../config/experiment.toml"),
    ),
    (
        "config/generate.toml",
        include_str!("../config/generate.toml"),
    ),
    ("config/scene.toml", include_str!("../config/scene.toml")),
    ("config/tables.toml", include_str!("../config/tables.toml")),
    (
        "config/wrts/box.toml",
        include_str!("../config/wrts/box.toml"),
    ),
    (
        "config/wrts/pitcher.toml",
        include_str!("../config/wrts/pitcher.toml"),
    ),
];

/// The shipped object definitions, by name.
const OBJECTS: &[(&str, &str)] = &[
    ("box", include_str!("../assets/objects/box.toml")),
    ("pitcher", include_str!("../assets/objects/pitcher.toml")),
];

/// The project's robot model (WAM + BH8-280).
pub const WAM_BH8_URDF: &str = include_str!("../assets/urdf/wam7_bh8.urdf");

/// The shipped demo scenario of the point robot.
pub const DEMO: &str = "config/demo.toml";
/// The shipped experiment parameters.
pub const EXPERIMENT: &str = "config/experiment.toml";
/// The shipped grasp-generation parameters.
pub const GENERATE: &str = "config/generate.toml";
/// The shipped scene (table and nominal object pose).
pub const SCENE: &str = "config/scene.toml";
/// The shipped off-line tables' parameters.
pub const TABLES: &str = "config/tables.toml";
/// The folder of the shipped WRT libraries.
pub const WRTS_DIR: &str = "config/wrts";

/// The path of `object`'s WRT library in `wrts_dir` (`config/wrts/pitcher.toml` for the shipped
/// folder [`WRTS_DIR`]).
pub fn wrt_library_path(wrts_dir: &Path, object: &str) -> PathBuf {
    wrts_dir.join(format!("{object}.toml"))
}

/// The shipped configuration paths (`config/scene.toml`, `config/wrts/box.toml`, ...).
pub fn config_names() -> impl Iterator<Item = &'static str> {
    CONFIGS.iter().map(|(n, _)| *n)
}

/// The text of the shipped configuration file `name` (as [`config_names`] spells it).
pub fn config_text(name: &str) -> Option<&'static str> {
    CONFIGS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The names of the shipped objects.
pub fn object_names() -> Vec<&'static str> {
    OBJECTS.iter().map(|(n, _)| *n).collect()
}

/// The definition of the shipped object `name`.
pub fn object_text(name: &str) -> Option<&'static str> {
    OBJECTS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Where a configuration path is read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A file on disk.
    File(PathBuf),
    /// The copy built into the binary.
    BuiltIn {
        /// The shipped path, as [`config_names`] spells it.
        name: &'static str,
        /// Its text.
        text: &'static str,
    },
}

impl Source {
    /// The name errors give it: the file's path, or `config/NAME (built in)`.
    pub fn origin(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::BuiltIn { name, .. } => format!("{name} (built in)"),
        }
    }

    /// The text.
    ///
    /// # Errors
    /// [`ErrorKind::Io`](crate::ErrorKind::Io) naming the file when it cannot be read.
    pub fn read(&self) -> Result<Cow<'static, str>> {
        match self {
            Source::File(p) => std::fs::read_to_string(p)
                .map(Cow::Owned)
                .map_err(|e| Error::io(p.display(), e)),
            Source::BuiltIn { text, .. } => Ok(Cow::Borrowed(text)),
        }
    }
}

/// The user's configuration folder from [`CONFIG_DIR_VAR`] (unset or empty: none).
pub fn user_config_dir() -> Option<PathBuf> {
    std::env::var_os(CONFIG_DIR_VAR)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
}

/// Where `path` is read from, with the user's folder of [`CONFIG_DIR_VAR`] (see the module
/// documentation for the order).
pub fn locate(path: &Path) -> Source {
    locate_in(path, user_config_dir().as_deref(), Path::new(""))
}

/// [`locate`] with the user's folder `user_dir` and relative paths taken from `base` (the
/// working directory when empty).
pub fn locate_in(path: &Path, user_dir: Option<&Path>, base: &Path) -> Source {
    let on_disk = base.join(path);
    let Ok(rest) = path.strip_prefix(CONFIG_PREFIX) else {
        return Source::File(on_disk);
    };
    if let Some(user) = user_dir.map(|d| d.join(rest)).filter(|p| p.is_file()) {
        return Source::File(user);
    }
    if on_disk.is_file() {
        return Source::File(on_disk);
    }
    let shipped = CONFIGS
        .iter()
        .find(|(n, _)| Path::new(n) == path)
        .map(|&(name, text)| Source::BuiltIn { name, text });
    shipped.unwrap_or(Source::File(on_disk))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_config_matches_its_file_and_parses_as_toml() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for name in config_names() {
            let text = config_text(name).unwrap();
            assert_eq!(
                text,
                std::fs::read_to_string(root.join(name)).unwrap(),
                "{name}"
            );
            toml::from_str::<toml::Table>(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        let on_disk = |dir: &str| {
            let mut v: Vec<String> = std::fs::read_dir(root.join(dir))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .map(|p| p.strip_prefix(root).unwrap().display().to_string())
                .collect();
            v.sort();
            v
        };
        let mut listed: Vec<String> = config_names().map(String::from).collect();
        listed.sort();
        let mut shipped = on_disk("config");
        shipped.extend(on_disk("config/wrts"));
        shipped.sort();
        assert_eq!(listed, shipped, "a file of config/ is not embedded");
    }

    #[test]
    fn a_user_folder_then_the_working_directory_then_the_built_in_copy() {
        let cwd = tempfile::tempdir().unwrap();
        let user = tempfile::tempdir().unwrap();
        let scene = Path::new(SCENE);
        let built_in = locate_in(scene, None, cwd.path());
        assert_eq!(
            built_in,
            Source::BuiltIn {
                name: SCENE,
                text: config_text(SCENE).unwrap()
            }
        );
        assert_eq!(built_in.origin(), "config/scene.toml (built in)");
        // A user folder without the file changes nothing.
        assert_eq!(locate_in(scene, Some(user.path()), cwd.path()), built_in);

        std::fs::create_dir_all(cwd.path().join("config")).unwrap();
        std::fs::write(cwd.path().join(SCENE), "x").unwrap();
        let here = Source::File(cwd.path().join(SCENE));
        assert_eq!(locate_in(scene, Some(user.path()), cwd.path()), here);
        assert_eq!(here.read().unwrap(), "x");

        std::fs::write(user.path().join("scene.toml"), "y").unwrap();
        let mine = locate_in(scene, Some(user.path()), cwd.path());
        assert_eq!(mine, Source::File(user.path().join("scene.toml")));
        assert_eq!(mine.read().unwrap(), "y");

        std::fs::create_dir_all(user.path().join("wrts")).unwrap();
        std::fs::write(user.path().join("wrts/cup.toml"), "z").unwrap();
        let cup = wrt_library_path(Path::new(WRTS_DIR), "cup");
        assert_eq!(
            locate_in(&cup, Some(user.path()), cwd.path()),
            Source::File(user.path().join("wrts/cup.toml"))
        );
    }

    #[test]
    fn other_paths_are_plain_files_and_a_missing_one_is_named() {
        let cwd = tempfile::tempdir().unwrap();
        let user = tempfile::tempdir().unwrap();
        std::fs::write(user.path().join("scene.toml"), "y").unwrap();
        for p in ["./config/scene.toml", "my/scene.toml", "scene.toml"] {
            assert_eq!(
                locate_in(Path::new(p), Some(user.path()), cwd.path()),
                Source::File(cwd.path().join(p)),
                "{p}"
            );
        }
        let missing = locate_in(Path::new("config/wrts/cup.toml"), None, cwd.path());
        assert_eq!(
            missing,
            Source::File(cwd.path().join("config/wrts/cup.toml"))
        );
        let e = missing.read().unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Io);
        assert!(e.to_string().contains("config/wrts/cup.toml"), "{e}");
    }
}
