//! Every `wrt` command the documentation shows, run as an installed binary (a copy outside the
//! repository, as `cargo install` leaves it) from an empty working folder: the shipped
//! configuration and WRT libraries are found without the repository, a user's folder
//! (`WRT_CONFIG_DIR`, `--config-dir`) replaces the files it holds, and an error is told once.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::support::wrt_command;

/// A copy of the `wrt` binary in a folder of its own (hard-linked when possible).
fn installed() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("wrt");
    if std::fs::hard_link(env!("CARGO_BIN_EXE_wrt"), &exe).is_err() {
        std::fs::copy(env!("CARGO_BIN_EXE_wrt"), &exe).unwrap();
    }
    (dir, exe)
}

fn stdout(args: &[&str], o: &Output) -> String {
    assert!(
        o.status.success(),
        "wrt {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// The shipped generation parameters cut down to one approach angle, a coarse grasp-point grid
/// and a one-pose robustness region, so that a debug build generates in about a second.
fn small_generate(dir: &Path) -> String {
    let shipped = wrt::shipped::config_text(wrt::shipped::GENERATE).unwrap();
    let mut text = shipped.to_owned();
    for (from, to) in [
        ("approach_angles = 8", "approach_angles = 1"),
        ("spacing = 0.04", "spacing = 0.1"),
        (
            "x = { resolution = 0.01, half_extent = 0.03 }",
            "x = { resolution = 0.01, half_extent = 0.0 }",
        ),
        (
            "y = { resolution = 0.01, half_extent = 0.03 }",
            "y = { resolution = 0.01, half_extent = 0.0 }",
        ),
        (
            "theta = { resolution = 0.1, half_extent = 0.3 }",
            "theta = { resolution = 0.1, half_extent = 0.0 }",
        ),
    ] {
        assert!(text.contains(from), "config/generate.toml lost {from:?}");
        text = text.replace(from, to);
    }
    let path = dir.join("generate.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn every_documented_command_runs_installed_from_an_empty_folder() {
    let (_bin, exe) = installed();
    let configs = tempfile::tempdir().unwrap();
    let (experiment, tables) = crate::experiment_cli::small_configs(configs.path());
    let generate = small_generate(configs.path());
    let cache = configs.path().join("cache");
    let cache = cache.to_str().unwrap();
    let joints = "0.1857,0.9703,-0.3660,1.6232,0.5132,0.6452,1.1201";
    // Each command, what its output must say (shipped files are named as built in), and the
    // files it must write into the working folder.
    let commands: Vec<(Vec<&str>, Vec<&str>, Vec<&str>)> = vec![
        (vec!["demo"], vec!["outcome: Success"], vec![]),
        (
            vec![
                "tables", "--object", "box", "--config", &tables, "--cache", cache,
            ],
            vec!["tables of config/wrts/box.toml (built in)", "top_grasp"],
            vec![],
        ),
        (
            vec![
                "experiment",
                "--object",
                "pitcher",
                "--quick",
                "--trials",
                "2",
                "--config",
                &experiment,
                "--tables-config",
                &tables,
                "--cache",
                cache,
            ],
            vec!["robust-ig", "wrote experiment-out/pitcher-trials.csv"],
            vec![
                "experiment-out/pitcher-trials.csv",
                "experiment-out/pitcher-success.png",
            ],
        ),
        (
            vec![
                "episode",
                "--object",
                "box",
                "--level",
                "2",
                "--seed",
                "7",
                "--panel",
                "200",
                "--config",
                &experiment,
                "--tables",
                &tables,
                "--cache",
                cache,
            ],
            vec!["outcome:", "wrote episode-out/step-01.png"],
            vec!["episode-out/step-01.png"],
        ),
        (
            vec![
                "wrts",
                "--object",
                "box",
                "--config",
                &generate,
                "--region",
                "0.01",
                "--region-theta",
                "0.1",
            ],
            vec!["candidates for box", "info_pair0"],
            vec![],
        ),
        (
            vec![
                "render", "scene", "--object", "pitcher", "--joints", joints, "--out", "s.png",
            ],
            vec!["wrote s.png"],
            vec!["s.png"],
        ),
        (
            vec![
                "render",
                "omega",
                "--object",
                "box",
                "--wrt",
                "top_grasp",
                "--out",
                "o.png",
            ],
            vec!["wrote o.png"],
            vec!["o.png"],
        ),
        (
            vec!["bench", "--json", "--budget-ms", "1"],
            vec!["\"grid_cells\":102541"],
            vec![],
        ),
    ];
    for (args, expected, files) in &commands {
        let cwd = tempfile::tempdir().unwrap();
        let o = wrt_command(&exe, cwd.path()).args(args).output().unwrap();
        let out = stdout(args, &o);
        for e in expected {
            assert!(
                out.contains(e),
                "wrt {}: no {e:?} in\n{out}",
                args.join(" ")
            );
        }
        for f in files {
            assert!(
                cwd.path().join(f).is_file(),
                "wrt {}: no {f}",
                args.join(" ")
            );
        }
    }
}

#[test]
fn a_users_config_folder_replaces_the_files_it_holds() {
    let (_bin, exe) = installed();
    let mine = tempfile::tempdir().unwrap();
    // Only tables.toml (a 3 x 3 x 3 grid): the library still comes built in.
    crate::support::coarse_tables_config(mine.path(), (0.01, 0.01), (0.1, 0.1));
    let cache = mine.path().join("cache");
    let cwd = tempfile::tempdir().unwrap();
    let args = [
        "tables",
        "--object",
        "box",
        "--cache",
        cache.to_str().unwrap(),
    ];
    let by_env = wrt_command(&exe, cwd.path())
        .args(args)
        .env(wrt::shipped::CONFIG_DIR_VAR, mine.path())
        .output()
        .unwrap();
    let out = stdout(&args, &by_env);
    assert!(
        out.contains("27 relative transforms") && out.contains("config/wrts/box.toml (built in)"),
        "{out}"
    );
    // The option says the same, and a library of the user's own replaces the shipped one.
    std::fs::create_dir(mine.path().join("wrts")).unwrap();
    let library = wrt::shipped::config_text("config/wrts/box.toml").unwrap();
    let renamed = library.replacen("name = \"top_grasp\"", "name = \"my_top_grasp\"", 1);
    assert_ne!(renamed, library, "config/wrts/box.toml has no top_grasp");
    std::fs::write(mine.path().join("wrts/box.toml"), renamed).unwrap();
    let dir = mine.path().to_str().unwrap();
    let mut with_option = vec!["--config-dir", dir];
    with_option.extend(args);
    let o = wrt_command(&exe, cwd.path())
        .args(&with_option)
        .output()
        .unwrap();
    let out = stdout(&with_option, &o);
    let own = mine.path().join("wrts/box.toml");
    assert!(
        out.contains("27 relative transforms")
            && out.contains(&format!("tables of {}", own.display()))
            && out.contains("my_top_grasp"),
        "{out}"
    );
}

#[test]
fn a_missing_file_or_folder_is_told_once() {
    let (_bin, exe) = installed();
    let cwd = tempfile::tempdir().unwrap();
    let o = wrt_command(&exe, cwd.path())
        .args(["tables", "--object", "box", "--wrts", "nosuch.toml"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("nosuch.toml"), "{err}");
    assert_eq!(err.matches("(os error 2)").count(), 1, "{err}");

    let o = wrt_command(&exe, cwd.path())
        .args(["--config-dir", "/nonexistent/mine", "demo"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--config-dir /nonexistent/mine: not a folder"),
        "{err}"
    );
    let o = wrt_command(&exe, cwd.path())
        .arg("demo")
        .env(wrt::shipped::CONFIG_DIR_VAR, "/nonexistent/mine")
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("WRT_CONFIG_DIR /nonexistent/mine: not a folder"),
        "{err}"
    );
}
