//! `wrt tables`: builds, caches, detects a damaged cache and rebuilds; bad input is named.

use std::path::Path;

use crate::support::run_wrt as wrt;

/// The shipped config with a 3 x 3 x 3 relative grid, so that a debug build is quick.
fn small_config(dir: &Path) -> String {
    crate::support::coarse_tables_config(dir, (0.01, 0.01), (0.1, 0.1))
}

#[test]
fn tables_are_built_then_loaded_then_rebuilt_when_damaged() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let cache = dir.path().join("cache");
    let args = [
        "tables",
        "--object",
        "pitcher",
        "--config",
        &config,
        "--cache",
        cache.to_str().unwrap(),
    ];
    let stdout = |o: std::process::Output| {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let first = stdout(wrt(&args));
    assert!(
        first.contains("27 relative transforms") && first.contains("built (Absent)"),
        "{first}"
    );
    let second = stdout(wrt(&args));
    assert!(
        second.contains("handle_grasp") && second.contains("cache"),
        "{second}"
    );
    let file = std::fs::read_dir(&cache)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let mut bytes = std::fs::read(&file).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x55;
    std::fs::write(&file, bytes).unwrap();
    let third = stdout(wrt(&args));
    assert!(third.contains("built (Corrupt"), "{third}");
}

#[test]
fn a_missing_library_and_a_bad_config_are_named() {
    let o = wrt(&[
        "tables",
        "--object",
        "box",
        "--wrts",
        "/nonexistent/box.toml",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/box.toml"));
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("tables.toml");
    std::fs::write(&bad, "speed = 3\n").unwrap();
    let o = wrt(&[
        "tables",
        "--object",
        "pitcher",
        "--config",
        bad.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("tables.toml") && err.contains("speed"),
        "{err}"
    );
}
