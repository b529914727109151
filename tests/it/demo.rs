//! The scripted demo episode on the point robot, and bad scenario files.

use std::path::{Path, PathBuf};
use wrt::policy::Ending;
use wrt::policy::Role;
use wrt::probe::demo::{self, Scenario};
use wrt::{ErrorKind, config};

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("config/demo.toml")
}

#[test]
fn shipped_scenario_localises_the_box_then_reaches_the_goal() {
    let s: Scenario = config::load_toml(&shipped()).unwrap();
    let demo = demo::run(&s).unwrap();
    let ep = &demo.episode;
    assert_eq!(ep.ending, Ending::Success);
    let last = ep.decisions.last().unwrap();
    assert_eq!(s.probes[last.planned.wrt].name, "touch_face_centre");
    assert_eq!(last.planned.chosen_for, Role::Goal);
    // information first: the prior is too wide for the goal's pre-image
    assert!(ep.information_actions() >= 1);
    let mut h = demo.prior.entropy();
    for d in &ep.decisions {
        assert!(
            d.entropy_after < h,
            "{} did not reduce entropy",
            s.probes[d.planned.wrt].name
        );
        h = d.entropy_after;
    }
    let w = ep.belief.most_likely_pose().unwrap();
    let t = s.true_pose;
    // at the true pose's cell or next to it (cells are 5 mm)
    let cell = 0.005 + 1e-9;
    assert!(
        (w.x - t.x).abs() <= cell && (w.y - t.y).abs() <= cell,
        "{w:?}"
    );
}

#[test]
fn same_seed_same_episode() {
    let s: Scenario = config::load_toml(&shipped()).unwrap();
    // wall times differ from run to run; everything else must not
    let untimed = || {
        let mut d = demo::run(&s).unwrap();
        d.episode
            .decisions
            .iter_mut()
            .for_each(|d| d.planned.decide_seconds = 0.0);
        d
    };
    assert!(untimed() == untimed(), "two runs with one seed differ");
}

fn with(text: &str, name: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

#[test]
fn unknown_field_names_the_file_and_the_key() {
    let text = std::fs::read_to_string(shipped())
        .unwrap()
        .replace("max_steps = 10", "max_steps = 10\nmax_stpes = 3");
    let (_d, path) = with(&text, "typo.toml");
    let e = config::load_toml::<Scenario>(&path).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Parse);
    let msg = e.to_string();
    assert!(
        msg.contains("typo.toml") && msg.contains("max_stpes"),
        "{msg}"
    );
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = config::load_toml::<Scenario>(Path::new("/nonexistent/demo.toml")).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io);
    assert!(e.to_string().contains("/nonexistent/demo.toml"));
}

#[test]
fn bad_values_are_refused_before_anything_runs() {
    let base = std::fs::read_to_string(shipped()).unwrap();
    for (from, to, kind, needle) in [
        (
            "resolution = 0.005, half_extent = 0.10 }\ny",
            "resolution = -0.005, half_extent = 0.10 }\ny",
            ErrorKind::InvalidConfig,
            "grid.x.resolution",
        ),
        ("delta = 0.1 ", "delta = 1.5 ", ErrorKind::Parse, "delta"),
        (
            "error_rate = 0.02",
            "error_rate = 0.7",
            ErrorKind::InvalidConfig,
            "error_rate",
        ),
        (
            "reading_noise = 0.002",
            "reading_noise = -1.0",
            ErrorKind::InvalidConfig,
            "reading_noise",
        ),
        (
            "std = [0.03, 0.03, 0.157]",
            "std = [0.03, 0.0, 0.157]",
            ErrorKind::InvalidConfig,
            "prior.std.y",
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        match config::parse_toml::<Scenario>(&text, "edited demo") {
            Err(e) => {
                assert_eq!(e.kind(), kind, "{to}: {e}");
                assert!(e.to_string().contains(needle), "{e}");
            }
            Ok(s) => {
                let e = demo::run(&s).unwrap_err();
                assert_eq!(e.kind(), kind, "{to}: {e}");
                assert!(e.to_string().contains(needle), "{e}");
            }
        }
    }
}

/// Regression: `wrt demo | head -1` made `println!` panic on the closed pipe.
///
/// The pipe has lost its last reader before the program starts, so its first write meets a
/// closed pipe whatever the timing, and the one right ending is death by SIGPIPE. (Closing the
/// read end after the spawn left that to the scheduler: the child could write its whole output,
/// 1 kB, which the pipe holds, before the close, or while a sibling test's child still held a
/// copy of the read end; it then exited 0 having met no closed pipe, which the test accepted,
/// and would have accepted without the fix.)
#[cfg(unix)]
#[test]
fn wrt_ends_quietly_when_its_output_pipe_is_closed() {
    use std::io::Write;
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};
    let (reader, mut writer) = std::io::pipe().unwrap();
    drop(reader);
    // A child another test thread forked meanwhile holds a copy of the read end until it execs
    // (close-on-exec). A write larger than any pipe's buffer ends only once no reader is left:
    // at once, or when that copy closes; after it no reader can ever appear again.
    let more_than_a_pipe_holds = vec![0u8; (1 << 20) + 1];
    let e = writer.write_all(&more_than_a_pipe_holds).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    let out = Command::new(env!("CARGO_BIN_EXE_wrt"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("demo")
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.signal(),
        Some(libc::SIGPIPE),
        "{:?}: {stderr}",
        out.status
    );
    assert_eq!(stderr, "", "a closed pipe is no error to report");
}
