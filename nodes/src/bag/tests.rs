//! Writer tests: bags written here are read back with the `mcap` crate's readers.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

use wrt_msgs::sensor_msgs::JointState;
use wrt_msgs::std_msgs::Header;
use wrt_msgs::{RosType, to_cdr};

use super::*;
use crate::ErrorKind;

fn joint_state(i: u32) -> Vec<u8> {
    let m = JointState {
        header: Header {
            stamp: wrt_msgs::builtin_interfaces::Time {
                sec: 100 + i as i32,
                nanosec: 7,
            },
            frame_id: "wam_base".into(),
        },
        name: vec!["j1".into(), "j2".into()],
        position: vec![f64::from(i), 0.5],
        velocity: vec![],
        effort: vec![],
    };
    to_cdr(&m).unwrap()
}

fn string_msg(s: &str) -> Vec<u8> {
    let mut v = vec![0, 1, 0, 0];
    v.extend_from_slice(&(s.len() as u32 + 1).to_le_bytes());
    v.extend_from_slice(s.as_bytes());
    v.push(0);
    v
}

fn opts(chunk_messages: u64) -> WriterOptions {
    WriterOptions {
        chunk_messages,
        ..WriterOptions::default()
    }
}

fn spec(name: &str, type_name: &str) -> TopicSpec {
    TopicSpec {
        name: name.into(),
        type_name: type_name.into(),
        qos: vec![OfferedQos::ros_default()],
    }
}

/// Writes `n` JointStates and `n` Strings, alternating, log times 1000, 1001, ...
fn write_two_topics(bag: &Path, n: u32, chunk_messages: u64) -> BagWriter {
    let defs = Definitions::new();
    let mut w = BagWriter::create(bag, opts(chunk_messages)).unwrap();
    let js = w
        .add_topic(&defs, spec("/wam/joint_states", JointState::TYPE_NAME))
        .unwrap();
    let st = w
        .add_topic(&defs, spec("/chatter", "std_msgs/msg/String"))
        .unwrap();
    for i in 0..n {
        w.write(js, 1000 + 2 * u64::from(i), &joint_state(i))
            .unwrap();
        w.write(st, 1001 + 2 * u64::from(i), &string_msg(&format!("m{i}")))
            .unwrap();
    }
    w
}

#[test]
fn finished_bag_has_everything_rosbag2_needs() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("run1");
    let info = write_two_topics(&bag, 5, 4).finish().unwrap();
    assert_eq!(info.message_count, 10);
    assert_eq!(info.starting_time.nanoseconds_since_epoch, 1000);
    assert_eq!(info.duration.nanoseconds, 9);

    let bytes = std::fs::read(bag.join("run1_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 10);
    assert_eq!(stats.channel_count, 2);
    assert_eq!(stats.schema_count, 2);
    // 4 messages a chunk: 4 + 4 + 2.
    assert_eq!(stats.chunk_count, 3);
    for c in summary.channels.values() {
        assert_eq!(c.message_encoding, "cdr");
        let schema = c.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        let defs = Definitions::new();
        assert_eq!(
            std::str::from_utf8(&schema.data).unwrap(),
            defs.schema(&schema.name).unwrap()
        );
        assert!(c.metadata["offered_qos_profiles"].contains("reliability: reliable"));
        let hash = &c.metadata["topic_type_hash"];
        assert_eq!(*hash, defs.type_hash(&schema.name).unwrap());
        assert!(hash.starts_with("RIHS01_") && hash.len() == 71, "{hash}");
    }
    let by_topic: BTreeMap<String, String> = summary
        .channels
        .values()
        .map(|c| (c.topic.clone(), c.metadata["topic_type_hash"].clone()))
        .collect();
    assert_eq!(by_topic["/wam/joint_states"], JointState::TYPE_HASH);
    // std_msgs/String is shipped as text: its hash is computed at run time, rosidl's value.
    assert_eq!(
        by_topic["/chatter"],
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
    );
    for t in &info.topics_with_message_count {
        assert_eq!(
            t.topic_metadata.type_description_hash,
            by_topic[&t.topic_metadata.name]
        );
    }
    let md = &summary.metadata_indexes;
    assert_eq!(md.len(), 1);
    assert_eq!(md[0].name, "rosbag2");
    let record = mcap::read::metadata(&bytes, &md[0]).unwrap();
    let serialized = &record.metadata["serialized_metadata"];
    assert!(
        serialized.contains("storage_identifier: mcap"),
        "{serialized}"
    );

    let mut seen = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        seen.push((
            m.channel.topic.clone(),
            m.log_time,
            m.publish_time,
            m.data.into_owned(),
        ));
    }
    assert_eq!(seen.len(), 10);
    for (k, (topic, log, publish, data)) in seen.iter().enumerate() {
        let i = (k / 2) as u32;
        assert_eq!(*log, 1000 + k as u64);
        if k % 2 == 0 {
            assert_eq!(topic, "/wam/joint_states");
            assert_eq!(*data, joint_state(i));
            // The header stamp, not the receive time.
            assert_eq!(*publish, (100 + u64::from(i)) * 1_000_000_000 + 7);
        } else {
            assert_eq!(topic, "/chatter");
            assert_eq!(*data, string_msg(&format!("m{i}")));
            assert_eq!(*publish, *log);
        }
    }

    let yaml = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    let back = BagInfo::from_metadata_yaml(&yaml, "metadata.yaml").unwrap();
    assert_eq!(back, info);
    assert_eq!(back.relative_file_paths, ["run1_0.mcap"]);
    assert_eq!(back.topics_with_message_count[0].message_count, 5);
    assert!(yaml.contains(&format!("type_description_hash: {}", JointState::TYPE_HASH)));

    // Both files readable by others, as rosbag2 writes them: 0666 less the umask.
    let mode = |f: &str| {
        use std::os::unix::fs::PermissionsExt;
        std::fs::metadata(bag.join(f)).unwrap().permissions().mode() & 0o777
    };
    let umask = umask();
    assert_eq!(mode("metadata.yaml"), 0o666 & !umask);
    assert_eq!(mode("run1_0.mcap"), 0o666 & !umask);
}

/// The process umask, from /proc (reading it with umask(2) would change it).
fn umask() -> u32 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("Umask:")).unwrap();
    u32::from_str_radix(line["Umask:".len()..].trim(), 8).unwrap()
}

#[test]
fn a_killed_writer_leaves_its_closed_chunks_readable_and_reindex_restores_the_bag() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("crash");
    let w = write_two_topics(&bag, 7, 4);
    assert_eq!(w.message_count(), 14);
    assert_eq!(w.durable_messages(), 12);
    // A SIGKILL runs no destructor: forget the writer so nothing more reaches the file.
    std::mem::forget(w);
    assert!(!bag.join("metadata.yaml").exists());

    let bytes = std::fs::read(bag.join("crash_0.mcap")).unwrap();
    let mut readable = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        match m {
            Ok(_) => readable += 1,
            Err(_) => break,
        }
    }
    assert_eq!(readable, 12);

    let r = reindex(&bag).unwrap();
    assert!(r.stopped_at.is_some());
    assert_eq!(r.info.message_count, 12);
    assert_eq!(r.info.topics_with_message_count[0].message_count, 6);
    assert_eq!(
        r.info.topics_with_message_count[0]
            .topic_metadata
            .offered_qos_profiles,
        [OfferedQos::ros_default()]
    );
    let bytes = std::fs::read(bag.join("crash_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, 12);
    let msgs: Vec<_> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(msgs.len(), 12);
    assert_eq!(msgs[0].publish_time, 100 * 1_000_000_000 + 7);
    assert_eq!(&*msgs[11].data, string_msg("m5").as_slice());
    assert!(bag.join("metadata.yaml").exists());
    // The hashes the recorder computed survive the reindex.
    for c in summary.channels.values() {
        let type_name = &c.schema.as_ref().unwrap().name;
        let hash = Definitions::new().type_hash(type_name).unwrap();
        assert_eq!(c.metadata["topic_type_hash"], hash);
    }
    assert_eq!(
        r.info.topics_with_message_count[0]
            .topic_metadata
            .type_description_hash,
        JointState::TYPE_HASH
    );
    // Only the bag's own files remain.
    let mut names: Vec<_> = std::fs::read_dir(&bag)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["crash_0.mcap", "metadata.yaml"]);
    // Reindexing a complete bag keeps it as it is.
    assert_eq!(reindex(&bag).unwrap().info.message_count, 12);
}

#[test]
fn a_reindexed_channel_without_a_hash_keeps_it_empty() {
    // A bag from a writer that knew no hash (an older recorder, another tool): rosbag2 writes
    // an empty type_description_hash for a type it has no hash of, and so does reindex.
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("nohash");
    let defs = Definitions::new();
    let mut w = BagWriter::create(&bag, opts(1)).unwrap();
    let schema = defs.schema("std_msgs/msg/String").unwrap();
    let t = w
        .add_topic_with_schema(
            spec("/chatter", "std_msgs/msg/String"),
            &schema,
            false,
            String::new(),
        )
        .unwrap();
    w.write(t, 5, &string_msg("a")).unwrap();
    w.write(t, 6, &string_msg("b")).unwrap();
    std::mem::forget(w);

    let r = reindex(&bag).unwrap();
    assert_eq!(r.info.message_count, 2);
    assert_eq!(
        r.info.topics_with_message_count[0]
            .topic_metadata
            .type_description_hash,
        ""
    );
    let bytes = std::fs::read(bag.join("nohash_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let c = summary.channels.values().next().unwrap();
    assert_eq!(c.metadata["topic_type_hash"], "");
    let yaml = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(yaml.contains("type_description_hash: \"\"\n"), "{yaml}");
}

#[test]
fn chunks_close_by_bytes_and_by_age() {
    let dir = tempfile::tempdir().unwrap();
    let defs = Definitions::new();
    let mut w = BagWriter::create(
        &dir.path().join("b"),
        WriterOptions {
            chunk_bytes: 100,
            chunk_messages: 1000,
            chunk_interval: Duration::from_millis(50),
        },
    )
    .unwrap();
    let t = w
        .add_topic(&defs, spec("/chatter", "std_msgs/msg/String"))
        .unwrap();
    // 31 bytes of record overhead + 15 of data: the third message passes 100 bytes.
    for _ in 0..3 {
        w.write(t, 1, &string_msg("abcdef")).unwrap();
    }
    assert_eq!(w.durable_messages(), 3);
    w.write(t, 2, &string_msg("x")).unwrap();
    let now = Instant::now();
    assert!(!w.flush_due(now).unwrap());
    assert!(w.flush_due(now + Duration::from_millis(60)).unwrap());
    assert_eq!(w.durable_messages(), 4);
    assert!(!w.flush_due(now + Duration::from_secs(5)).unwrap());
}

#[test]
fn bad_input_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let defs = Definitions::new();

    let full = dir.path().join("full");
    std::fs::create_dir_all(&full).unwrap();
    std::fs::write(full.join("x"), "").unwrap();
    let e = BagWriter::create(&full, WriterOptions::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().contains("full"), "{e}");

    for (o, field) in [
        (
            WriterOptions {
                chunk_bytes: 0,
                ..WriterOptions::default()
            },
            "chunk_bytes",
        ),
        (
            WriterOptions {
                chunk_messages: 0,
                ..WriterOptions::default()
            },
            "chunk_messages",
        ),
        (
            WriterOptions {
                chunk_interval: Duration::ZERO,
                ..WriterOptions::default()
            },
            "chunk_interval",
        ),
    ] {
        let e = BagWriter::create(&dir.path().join(field), o).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Invalid);
        assert!(e.to_string().contains(field), "{e}");
    }

    let mut w = BagWriter::create(&dir.path().join("ok"), WriterOptions::default()).unwrap();
    for bad in ["chatter", "/", "/a/", "/a//b", "/a b"] {
        let e = w
            .add_topic(&defs, spec(bad, "std_msgs/msg/String"))
            .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Name, "{bad}");
        assert!(e.to_string().contains(bad), "{e}");
    }
    let e = w
        .add_topic(&defs, spec("/x", "nope_msgs/msg/Nope"))
        .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::UnknownType);
    let t = w
        .add_topic(&defs, spec("/x", "std_msgs/msg/String"))
        .unwrap();
    let e = w
        .add_topic(&defs, spec("/x", "std_msgs/msg/String"))
        .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().contains("/x"), "{e}");

    for data in [&[][..], &[0, 1, 0][..], &[7, 7, 0, 0, 1][..]] {
        let e = w.write(t, 1, data).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Invalid);
        assert!(e.to_string().contains("/x"), "{e}");
    }
    let e = w.write(TopicId(9), 1, &string_msg("a")).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::State);
    assert_eq!(w.message_count(), 0);
    w.finish().unwrap();

    let e = reindex(&dir.path().join("nothing")).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io);
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = reindex(&empty).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().contains("found 0"), "{e}");
    std::fs::write(empty.join("junk.mcap"), b"not an mcap file").unwrap();
    let e = reindex(&empty).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Mcap);
    assert!(e.to_string().contains("junk.mcap"), "{e}");
}

#[test]
fn header_stamps_are_read_from_the_bytes() {
    let js = joint_state(3);
    assert_eq!(header_stamp(&js), Some(103 * 1_000_000_000 + 7));
    let mut be = vec![0, 0, 0, 0];
    be.extend_from_slice(&5i32.to_be_bytes());
    be.extend_from_slice(&9u32.to_be_bytes());
    assert_eq!(header_stamp(&be), Some(5_000_000_009));
    assert_eq!(header_stamp(&js[..11]), None);
    let mut neg = js.clone();
    neg[4..8].copy_from_slice(&(-1i32).to_le_bytes());
    assert_eq!(header_stamp(&neg), None);
    let mut big = js.clone();
    big[8..12].copy_from_slice(&1_000_000_000u32.to_le_bytes());
    assert_eq!(header_stamp(&big), None);
    assert_eq!(header_stamp(&[9, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]), None);
}
