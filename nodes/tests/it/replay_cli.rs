//! The `wrt_replay` program on bags of the demo episode: its table, exit status and errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use wrt_nodes::replay::demo::{demo_events, write_bag};
use wrt_nodes::replay::{Recorded, Topics};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn events() -> &'static [(u64, Recorded)] {
    static EVENTS: OnceLock<Vec<(u64, Recorded)>> = OnceLock::new();
    EVENTS.get_or_init(|| {
        let s = wrt::config::load_toml(&root().join("config/demo.toml")).unwrap();
        demo_events(&s).unwrap()
    })
}

fn replay(bag: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wrt_replay"))
        .arg(bag)
        .args(["--params-file", "config/belief_estimator.yaml"])
        .args(extra)
        .current_dir(root())
        .output()
        .expect("wrt_replay runs")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_faithful_bag_exits_0_with_a_row_per_input() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    write_bag(&bag, &Topics::default(), events()).unwrap();
    let o = replay(&bag, &[]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    let inputs = events()
        .iter()
        .filter(|(_, m)| !matches!(m, Recorded::Belief(_)))
        .count();
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert_eq!(rows.len(), inputs, "{out}");
    assert!(
        rows.iter()
            .all(|r| r.ends_with(" ok") || r.ends_with(" stored")),
        "{out}"
    );
    assert!(out.contains("reproduced"), "{out}");
}

#[test]
fn a_tampered_contact_exits_1_naming_its_step() {
    let mut ev = events().to_vec();
    let (row, id) = {
        let mut row = 0;
        let mut found = None;
        for (_, m) in ev.iter_mut() {
            if !matches!(m, Recorded::Belief(_)) {
                row += 1;
            }
            if let Recorded::Contact(c) = m {
                c.joint_positions[0] += 0.004;
                found = Some((row, c.command_id));
                break;
            }
        }
        found.unwrap()
    };
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    write_bag(&bag, &Topics::default(), &ev).unwrap();
    let o = replay(&bag, &[]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(
        err.contains(&format!(
            "mismatch at step {row} (contact for command {id})"
        )),
        "{err}"
    );
    let last = out.lines().last().unwrap();
    assert!(
        last.contains("MISMATCH"),
        "the table stops at the mismatch: {out}"
    );
}

#[test]
fn unusable_input_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let o = replay(&dir.path().join("no_such_bag"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("no_such_bag"), "{}", text(&o).1);
    let bag = dir.path().join("bag");
    write_bag(&bag, &Topics::default(), &events()[..2]).unwrap();
    let cut = dir.path().join("cut.mcap");
    let whole = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    std::fs::write(&cut, &whole[..whole.len() / 2]).unwrap();
    let o = replay(&cut, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).1.contains("cut.mcap") && text(&o).1.contains("--reindex"),
        "{}",
        text(&o).1
    );
    for (args, needle) in [
        (&["-p", "model:=no_such_model"][..], "no_such_model"),
        (&["-p", "max_markers:=-1"][..], "max_markers"),
        (
            &["--params-file", "/nonexistent.yaml"][..],
            "/nonexistent.yaml",
        ),
        (&["--ros-args", "--bogus"][..], "--bogus"),
        (
            &["-p", "probe_scenario:=/nonexistent.toml"][..],
            "/nonexistent.toml",
        ),
    ] {
        let o = replay(&bag, args);
        let (out, err) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {out}{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn render_draws_one_png_per_recorded_belief() {
    let ev = events();
    // The prior's belief and the first update's: two pictures.
    let second = ev
        .iter()
        .enumerate()
        .filter(|(_, (_, m))| matches!(m, Recorded::Belief(_)))
        .nth(1)
        .map(|(i, _)| i)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    write_bag(&bag, &Topics::default(), &ev[..=second]).unwrap();
    let pictures = dir.path().join("pictures");
    let o = replay(&bag, &["--render", pictures.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    let mut names: Vec<String> = std::fs::read_dir(&pictures)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["belief_001.png", "belief_002.png"]);
    for n in &names {
        let bytes = std::fs::read(pictures.join(n)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }
    // A file where the folder should be.
    let o = replay(
        &bag,
        &["--render", bag.join("metadata.yaml").to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("--render"), "{}", text(&o).1);
}

#[test]
fn remapped_topics_are_read_under_the_names_the_node_used() {
    let ev = events();
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    let topics = Topics {
        initial_estimate: "/vision/estimate".into(),
        ..Topics::default()
    };
    write_bag(&bag, &topics, &ev[..2]).unwrap();
    let o = replay(&bag, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).1.contains("no message on /wrt/initial_estimate"),
        "{}",
        text(&o).1
    );
    let o = replay(
        &bag,
        &[
            "--ros-args",
            "-r",
            "/wrt/initial_estimate:=/vision/estimate",
        ],
    );
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(out.contains("all 1 recorded beliefs reproduced"), "{out}");
}
