//! Replay of bags written in-process by the recorder's writer from the demo episode.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use wrt::probe::demo::Scenario;
use wrt_msgs::msg::ContactObservation;

use super::demo::{DEMO_PERIOD, demo_events, probe_contact, probe_estimator, write_bag};
use super::*;
use crate::ErrorKind;
use crate::estimator::{output_settings, params_table};

fn scenario_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/demo.toml")
}

fn scenario() -> Scenario {
    wrt::config::load_toml(&scenario_path()).unwrap()
}

/// The demo episode's messages, computed once (the episode's selection is the slow part).
fn events() -> &'static [(u64, Recorded)] {
    static EVENTS: OnceLock<Vec<(u64, Recorded)>> = OnceLock::new();
    EVENTS.get_or_init(|| demo_events(&scenario()).unwrap())
}

/// The demo's messages up to the belief answering its second contact: enough for the cases
/// that need a few steps, at a fraction of the full episode's replay time.
fn short() -> &'static [(u64, Recorded)] {
    let ev = events();
    let second = ev
        .iter()
        .enumerate()
        .filter(|(_, (_, m))| matches!(m, Recorded::Contact(_)))
        .nth(1)
        .map(|(i, _)| i)
        .unwrap();
    &ev[..second + 2]
}

fn bag_of(events: &[(u64, Recorded)]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    write_bag(&bag, &Topics::default(), events).unwrap();
    (dir, bag)
}

fn steps(recording: &Recording) -> (Vec<ReplayRow>, usize) {
    let est = probe_estimator(&scenario(), 1000).unwrap();
    let settings = output_settings(&params_table().resolve([]).unwrap()).unwrap();
    let mut replay = Replay::new(est, settings, recording);
    let steps: Vec<ReplayRow> = replay.by_ref().collect();
    (steps, replay.compared())
}

fn replay_events(events: &[(u64, Recorded)]) -> (Vec<ReplayRow>, usize) {
    let (_dir, bag) = bag_of(events);
    steps(&Recording::read(&bag, &Topics::default()).unwrap())
}

fn inputs(events: &[(u64, Recorded)]) -> usize {
    events
        .iter()
        .filter(|(_, m)| !matches!(m, Recorded::Belief(_)))
        .count()
}

fn first_mismatch(steps: &[ReplayRow]) -> Option<&ReplayRow> {
    steps.iter().find(|s| s.verdict.is_mismatch())
}

#[test]
fn a_recorded_episode_replays_exactly() {
    let ev = events();
    let contacts = ev
        .iter()
        .filter(|(_, m)| matches!(m, Recorded::Contact(_)))
        .count();
    assert!(contacts >= 2, "the demo runs several trajectories");
    let (_dir, bag) = bag_of(ev);
    let recording = Recording::read(&bag, &Topics::default()).unwrap();
    assert_eq!(recording.events.len(), ev.len());
    assert_eq!(recording.beliefs(), contacts + 1);
    let (steps, compared) = steps(&recording);
    assert_eq!(first_mismatch(&steps), None);
    assert_eq!(steps.len(), inputs(ev), "one row per input");
    assert_eq!(compared, contacts + 1, "every recorded belief was compared");
    for s in &steps {
        match s.kind {
            RowKind::Estimate | RowKind::Contact => {
                assert_eq!(s.verdict, Verdict::Match, "{s:?}");
                assert_eq!(s.max_dp, Some(0.0), "same code, same numbers: {s:?}");
                assert!(s.recorded_cell.is_some() && s.recorded_cell == s.replayed_cell);
            }
            RowKind::Command => assert_eq!(s.verdict, Verdict::Stored),
            other => panic!("unexpected row {other:?}"),
        }
    }
    // Reading the .mcap file itself gives the same recording.
    let file = crate::bag::find_mcap(&bag).unwrap();
    assert_eq!(
        Recording::read(&file, &Topics::default()).unwrap().events,
        recording.events
    );
}

/// Changes the reading of the `n`-th contact (0-based) by `delta` metres.
fn tampered(n: usize, delta: f64) -> (Vec<(u64, Recorded)>, usize) {
    let mut ev = short().to_vec();
    let mut seen = 0;
    let mut row = 0;
    for (_, m) in ev.iter_mut() {
        if !matches!(m, Recorded::Belief(_)) {
            row += 1;
        }
        if let Recorded::Contact(c) = m {
            if seen == n {
                c.joint_positions[0] += delta;
                return (ev, row);
            }
            seen += 1;
        }
    }
    panic!("the demo has no contact #{n}")
}

#[test]
fn a_tampered_contact_is_a_mismatch_at_its_step() {
    let (ev, row) = tampered(1, 0.004);
    let (steps, _) = replay_events(&ev);
    let m = first_mismatch(&steps).expect("the tampered reading is noticed");
    assert_eq!(m.index, row, "{m:?}");
    assert_eq!(m.kind, RowKind::Contact);
    assert_eq!(m.command_id, Some(2));
    assert!(m.max_dp.unwrap() > TOLERANCE, "{m:?}");
    assert!(
        steps[..row - 1]
            .iter()
            .all(|s| matches!(s.verdict, Verdict::Match | Verdict::Stored)),
        "the steps before it still match"
    );
}

#[test]
fn a_reading_the_replay_refuses_is_a_mismatch_at_its_step() {
    // 3 m along a probe of 0.4 m: impossible, so the replay keeps its belief while the bag
    // shows the recorded node's update right after.
    let (ev, row) = tampered(0, 3.0);
    let (steps, _) = replay_events(&ev);
    let m = first_mismatch(&steps).unwrap();
    assert_eq!(m.index, row);
    let Verdict::Mismatch(what) = &m.verdict else {
        unreachable!()
    };
    assert!(
        what.contains("the replay made none") && what.contains("impossible"),
        "{what}"
    );
}

#[test]
fn messages_both_refused_are_not_mismatches() {
    let mut ev = short().to_vec();
    // A contact for an unknown command, inserted right after the first belief: the recorded
    // node refused it too (no belief follows it before the next input).
    let t = ev[1].0 + DEMO_PERIOD / 2;
    ev.insert(2, (t, Recorded::Contact(probe_contact(99, true, 0.2))));
    let (steps, compared) = replay_events(&ev);
    assert_eq!(first_mismatch(&steps), None);
    let refused = &steps[1];
    assert_eq!(refused.command_id, Some(99));
    assert!(
        matches!(&refused.verdict, Verdict::Refused(r) if r.contains("unknown command id 99")),
        "{refused:?}"
    );
    assert_eq!(compared, short().len() - inputs(short()));
}

#[test]
fn missing_and_extra_beliefs_are_mismatches() {
    let ev = short();
    // The last belief was not recorded.
    let (steps, _) = replay_events(&ev[..ev.len() - 1]);
    let m = first_mismatch(&steps).unwrap();
    assert_eq!(m.index, steps.len());
    assert!(
        matches!(&m.verdict, Verdict::Mismatch(w) if w.contains("all used")),
        "{m:?}"
    );
    // One belief too many at the end.
    let mut more = ev.to_vec();
    let (t, last) = more.last().cloned().unwrap();
    more.push((t + DEMO_PERIOD, last));
    let (steps, _) = replay_events(&more);
    let m = first_mismatch(&steps).unwrap();
    assert_eq!(m.kind, RowKind::End);
    assert!(
        matches!(&m.verdict, Verdict::Mismatch(w) if w.contains("1 recorded beliefs")),
        "{m:?}"
    );
}

#[test]
fn a_latched_belief_from_before_the_recording_is_skipped() {
    let mut ev = short().to_vec();
    // The last belief of an earlier session, received by the recorder when it subscribed.
    let old = ev.last().unwrap().1.clone();
    ev.insert(0, (ev[0].0 - DEMO_PERIOD, old));
    let (steps, compared) = replay_events(&ev);
    assert_eq!(first_mismatch(&steps), None);
    assert_eq!(steps[0].kind, RowKind::Belief);
    assert_eq!(steps[0].verdict, Verdict::Skipped);
    assert_eq!(compared, short().len() - inputs(short()));
}

/// Regression: the recorder logged the estimator's prior a moment before the latched estimate
/// that made it (it received the estimate later than the estimator did), and the replay skipped
/// that prior as a leftover, then compared every later belief with the wrong one.
#[test]
fn a_prior_logged_before_its_estimate_is_compared_not_skipped() {
    let mut ev = short().to_vec();
    assert!(matches!(ev[0].1, Recorded::Estimate(_)), "{:?}", ev[0].1);
    let prior = ev
        .iter()
        .position(|(_, m)| matches!(m, Recorded::Belief(b) if b.command_id == 0))
        .unwrap();
    assert_eq!(prior, 1, "the prior follows the estimate");
    let t0 = ev[0].0;
    ev[1].0 = t0;
    ev[0].0 = t0 + 1;
    ev.swap(0, 1);
    let (steps, compared) = replay_events(&ev);
    assert_eq!(first_mismatch(&steps), None, "{steps:?}");
    assert!(steps.iter().all(|s| s.verdict != Verdict::Skipped));
    assert_eq!(compared, short().len() - inputs(short()));
}

#[test]
fn wrong_parameters_show_as_a_grid_mismatch() {
    let (_dir, bag) = bag_of(short());
    let recording = Recording::read(&bag, &Topics::default()).unwrap();
    let mut s = scenario();
    s.grid.x.resolution = 0.01;
    let settings = output_settings(&params_table().resolve([]).unwrap()).unwrap();
    let mut replay = Replay::new(probe_estimator(&s, 1000).unwrap(), settings, &recording);
    let first = replay.next_step().unwrap();
    assert_eq!(first.index, 1);
    assert!(
        matches!(&first.verdict, Verdict::Mismatch(w) if w.contains("the grid differs")),
        "{first:?}"
    );
}

#[test]
fn compare_reports_what_differs_first() {
    let Some(Recorded::Belief(b)) = events()
        .iter()
        .rev()
        .map(|(_, m)| m)
        .find(|m| matches!(m, Recorded::Belief(_)))
        .cloned()
    else {
        unreachable!()
    };
    let grid = wrt::belief::Grid::new(&scenario().grid).unwrap();
    let same = compare(&b, &b, &grid);
    assert_eq!(same.difference, None);
    assert_eq!(same.max_dp, 0.0);
    assert!(same.recorded_cell.is_some());

    let mut nan = b.clone();
    nan.probabilities[0] = f64::NAN;
    let c = compare(&b, &nan, &grid);
    assert!(c.max_dp.is_nan());
    assert!(c.difference.unwrap().contains("differs by NaN"));

    let mut off = b.clone();
    off.probabilities[1] += 2e-12;
    let c = compare(&b, &off, &grid);
    let cell = b.cell_indices[1];
    assert!(
        c.difference
            .as_deref()
            .unwrap()
            .contains(&format!("p(cell {cell})"))
    );
    let mut within = b.clone();
    within.probabilities[1] += 5e-13;
    assert_eq!(compare(&b, &within, &grid).difference, None);

    let mut fewer = b.clone();
    fewer.cell_indices.pop();
    fewer.probabilities.pop();
    let c = compare(&b, &fewer, &grid);
    assert!(c.difference.unwrap().contains("cells with mass"), "");
    assert_eq!(c.max_dp, *b.probabilities.last().unwrap());

    let mut failed = b.clone();
    failed.failed_probability = 0.25;
    let c = compare(&b, &failed, &grid);
    assert!(c.difference.unwrap().contains("p(failed)"));

    let mut moved = b.clone();
    moved.most_likely_pose.x += grid.x.step;
    let c = compare(&b, &moved, &grid);
    assert!(c.difference.unwrap().contains("most likely cell"));
    assert_ne!(c.recorded_cell, c.replayed_cell);
}

#[test]
fn a_missing_bag_or_folder_without_mcap_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let e = Recording::read(&dir.path().join("nope"), &Topics::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io);
    assert!(e.to_string().contains("nope"), "{e}");
    let e = Recording::read(dir.path(), &Topics::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().contains("found 0"), "{e}");
}

#[test]
fn a_truncated_or_corrupt_file_is_an_mcap_error() {
    let (_dir, bag) = bag_of(short());
    let file = crate::bag::find_mcap(&bag).unwrap();
    let bytes = std::fs::read(&file).unwrap();
    for cut in [bytes.len() - 1, bytes.len() / 2, 20] {
        std::fs::write(&file, &bytes[..cut]).unwrap();
        let e = Recording::read(&bag, &Topics::default()).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Mcap, "cut at {cut}: {e}");
        assert!(e.to_string().contains(file.to_str().unwrap()), "{e}");
    }
    std::fs::write(&file, b"not an mcap file at all").unwrap();
    let e = Recording::read(&file, &Topics::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Mcap);
}

#[test]
fn a_bag_without_the_needed_topics_is_an_error() {
    let no_beliefs: Vec<_> = short()
        .iter()
        .filter(|(_, m)| !matches!(m, Recorded::Belief(_)))
        .cloned()
        .collect();
    let (_dir, bag) = bag_of(&no_beliefs);
    let e = Recording::read(&bag, &Topics::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::MissingTopic);
    assert!(e.to_string().contains("no message on /wrt/belief"), "{e}");

    // The node ran with remapped topics: the defaults find nothing, the remapped names work.
    let remapped = Topics {
        initial_estimate: "/vision/estimate".into(),
        ..Topics::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("remapped");
    write_bag(&bag, &remapped, short()).unwrap();
    let e = Recording::read(&bag, &Topics::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::MissingTopic);
    assert!(e.to_string().contains("/wrt/initial_estimate"), "{e}");
    assert_eq!(
        Recording::read(&bag, &remapped).unwrap().events.len(),
        short().len()
    );

    // A topic of the right name with another type.
    let wrong = Topics {
        belief: "/wrt/contact_observation".into(),
        contact_observation: "/wrt/belief".into(),
        ..Topics::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("swapped");
    write_bag(&bag, &wrong, short()).unwrap();
    let e = Recording::read(&bag, &Topics::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::MissingTopic);
    assert!(e.to_string().contains("replay needs"), "{e}");
}

#[test]
fn a_message_that_does_not_decode_names_topic_and_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bad");
    let defs = crate::bag::Definitions::new();
    let mut w = crate::bag::BagWriter::create(&bag, Default::default()).unwrap();
    let spec = |name: &str, type_name: &str| crate::bag::TopicSpec {
        name: name.into(),
        type_name: type_name.into(),
        qos: vec![],
    };
    let est = w
        .add_topic(
            &defs,
            spec(
                "/wrt/initial_estimate",
                "geometry_msgs/msg/PoseWithCovarianceStamped",
            ),
        )
        .unwrap();
    let contact = w
        .add_topic(
            &defs,
            spec(
                "/wrt/contact_observation",
                "wrt_msgs/msg/ContactObservation",
            ),
        )
        .unwrap();
    let Recorded::Estimate(m) = &events()[0].1 else {
        unreachable!()
    };
    w.write(est, 10, &wrt_msgs::to_cdr(m).unwrap()).unwrap();
    let mut bytes = wrt_msgs::to_cdr(&ContactObservation::default()).unwrap();
    // cut inside the fields: the decoder runs out of data
    bytes.truncate(10);
    w.write(contact, 20, &bytes).unwrap();
    w.finish().unwrap();
    let e = Recording::read(&bag, &Topics::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Decode);
    let text = e.to_string();
    assert!(
        text.contains("message #1 on /wrt/contact_observation") && text.contains("log time 20"),
        "{text}"
    );
}
