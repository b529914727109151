//! `experiment::ArmFiles`: the one assembly of `config/` into the arm's scene, library, tables
//! and setup, and the errors that name the file that was wrong.

use std::path::{Path, PathBuf};
use wrt::ErrorKind;
use wrt::experiment::ArmFiles;
use wrt::world::{Pose2, SceneConfig};

fn repo(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

/// The shipped files for `object`, read from the repository's `config/`.
fn files(object: &str) -> ArmFiles {
    ArmFiles {
        scene: repo("config/scene.toml"),
        tables: repo("config/tables.toml"),
        experiment: repo("config/experiment.toml"),
        wrts_dir: repo("config/wrts"),
        ..ArmFiles::shipped(object)
    }
}

/// The kind and the text of the error `files` are refused with.
fn refused(files: ArmFiles) -> (ErrorKind, String) {
    let e = files.load().unwrap_err();
    (e.kind(), e.to_string())
}

/// `text` as a file `name` in a fresh temporary folder.
fn written(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

#[test]
fn the_nominal_pose_of_the_scene_file_places_the_grid_the_estimate_and_the_scene() {
    let scene: SceneConfig = wrt::config::load_toml(&repo("config/scene.toml")).unwrap();
    for object in ["box", "pitcher"] {
        let parts = files(object).load().unwrap();
        assert_eq!(parts.nominal(), scene.pose);
        assert_eq!(parts.scene.pose(), scene.pose);
        assert_eq!(parts.library.object, object);
        assert_eq!(parts.scene.object().name(), object);
        let centre = parts.grid.center(parts.grid.nearest(&scene.pose));
        assert!((centre.x - scene.pose.x).abs() < 1e-12, "{centre:?}");
        assert!((centre.y - scene.pose.y).abs() < 1e-12, "{centre:?}");
        assert!(parts.params().unwrap().guarded_script.is_some());
    }
}

#[test]
fn moving_the_scenes_pose_moves_everything_placed_at_it() {
    let text = std::fs::read_to_string(repo("config/scene.toml"))
        .unwrap()
        .replace("pose = { x = 0.65,", "pose = { x = 0.6,");
    let (_dir, scene) = written("scene.toml", &text);
    let parts = ArmFiles {
        scene,
        ..files("box")
    }
    .load()
    .unwrap();
    assert_eq!(parts.nominal(), Pose2::new(0.6, 0.0, 0.0));
    let g = parts
        .grid
        .center(parts.grid.nearest(&Pose2::new(0.6, 0.0, 0.0)));
    assert!((g.x - 0.6).abs() < 1e-12, "{g:?}");
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let (kind, shown) = refused(ArmFiles {
        tables: "/nonexistent/tables.toml".into(),
        ..files("box")
    });
    assert_eq!(kind, ErrorKind::Io);
    assert!(shown.contains("/nonexistent/tables.toml"), "{shown}");
    let (kind, shown) = refused(ArmFiles {
        wrts_dir: "/nonexistent".into(),
        ..files("box")
    });
    assert_eq!(kind, ErrorKind::Io);
    assert!(shown.contains("/nonexistent/box.toml"), "{shown}");
}

#[test]
fn a_file_of_the_wrong_kind_is_a_parse_error_naming_it() {
    let mut f = files("box");
    f.experiment = f.scene.clone();
    let (kind, shown) = refused(f);
    assert_eq!(kind, ErrorKind::Parse);
    assert!(shown.contains("scene.toml"), "{shown}");
}

#[test]
fn bad_values_are_refused_naming_the_file_and_the_field() {
    let experiment = std::fs::read_to_string(repo("config/experiment.toml"))
        .unwrap()
        .replace("prune_below = 1e-9", "prune_below = 1.5");
    let (_d1, path) = written("experiment.toml", &experiment);
    let e = ArmFiles {
        experiment: path.clone(),
        ..files("box")
    }
    .load()
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    let shown = e.to_string();
    assert!(
        shown.contains("experiment.toml") && shown.contains("prune_below"),
        "{shown}"
    );

    let scene = std::fs::read_to_string(repo("config/scene.toml"))
        .unwrap()
        .replace("pose = { x = 0.65,", "pose = { x = 5.0,");
    let (_d2, path) = written("scene.toml", &scene);
    let (kind, shown) = refused(ArmFiles {
        scene: path,
        ..files("box")
    });
    assert_eq!(kind, ErrorKind::InvalidConfig);
    assert!(shown.contains("scene.toml"), "{shown}");
}

#[test]
fn a_library_of_another_object_is_refused() {
    let (kind, shown) = refused(ArmFiles {
        library: Some(repo("config/wrts/pitcher.toml")),
        ..files("box")
    });
    assert_eq!(kind, ErrorKind::InvalidConfig);
    assert!(
        shown.contains("pitcher.toml: object") && shown.contains("\"box\""),
        "{shown}"
    );
}
