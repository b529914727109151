//! `wrt replay`: forwards its arguments to the `wrt_replay` program found beside the `wrt`
//! executable or on PATH, and passes its exit status on; names the build command when missing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A folder under the target directory holding a link to the `wrt` binary (hard-linked: the
/// program looks beside its resolved path, which a symlink would point back to target/).
fn wrt_in_own_folder() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let wrt = dir.path().join("wrt");
    if std::fs::hard_link(env!("CARGO_BIN_EXE_wrt"), &wrt).is_err() {
        std::fs::copy(env!("CARGO_BIN_EXE_wrt"), &wrt).unwrap();
    }
    (dir, wrt)
}

/// A stand-in `wrt_replay` in `dir` that prints its arguments and exits with status 3.
fn fake_replay(dir: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let p = dir.join("wrt_replay");
    std::fs::write(
        &p,
        "#!/bin/sh\nprintf 'args:'\nprintf ' [%s]' \"$@\"\nexit 3\n",
    )
    .unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
}

fn run(wrt: &Path, path: &Path, args: &[&str]) -> Output {
    Command::new(wrt)
        .arg("replay")
        .args(args)
        .env("PATH", path)
        .output()
        .expect("wrt runs")
}

const ARGS: [&str; 6] = [
    "bag dir",
    "--params-file",
    "p.yaml",
    "-p",
    "model:=probe",
    "--help",
];
const FORWARDED: &str = "args: [bag dir] [--params-file] [p.yaml] [-p] [model:=probe] [--help]";

#[test]
fn replay_runs_the_program_beside_wrt_with_every_argument() {
    let (dir, wrt) = wrt_in_own_folder();
    fake_replay(dir.path());
    let empty = tempfile::tempdir().unwrap();
    let o = run(&wrt, empty.path(), &ARGS);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&o.stdout), FORWARDED);
}

#[test]
fn replay_falls_back_to_path() {
    let (_dir, wrt) = wrt_in_own_folder();
    let bin = tempfile::tempdir().unwrap();
    fake_replay(bin.path());
    let o = run(&wrt, bin.path(), &ARGS);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&o.stdout), FORWARDED);
}

#[test]
fn replay_without_the_program_names_the_build_command() {
    let (dir, wrt) = wrt_in_own_folder();
    // Not executable: not a program to run.
    std::fs::write(dir.path().join("wrt_replay"), "").unwrap();
    let empty = tempfile::tempdir().unwrap();
    let o = run(&wrt, empty.path(), &["bag"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cargo build -p wrt_nodes --bin wrt_replay") && err.contains("PATH"),
        "{err}"
    );
}
