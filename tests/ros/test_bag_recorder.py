"""The bag recorder (nodes/src/bag/recorder.rs) records rclpy publishers into a rosbag2 bag.

Bags are opened with two independent readers, rosbags (the bag folder with metadata.yaml) and
mcap-ros2-support (the .mcap file), and must give back the published values. Each topic's RIHS01
type hash in the bag equals rosbags' `hash_rihs01` and the hash the rclpy publisher advertises
(what rosbag2 itself would record), and the recorder's readers advertise the same. A recorder killed
with SIGKILL must leave every message of its closed chunks readable, and --reindex must make
that bag whole again.
"""

import copy
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from conftest import ROOT, plain
from geometry_msgs.msg import Twist, Vector3
from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader, make_reader
from mcap_ros2.decoder import DecoderFactory
from peer import Peer as PeerBase
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from std_msgs.msg import String
from test_cdr import examples
from wrt_msgs.msg import Belief, ContactObservation


def recorder_cmd():
    exe = os.environ.get("WRT_BAG_RECORDER")
    if exe:
        return [exe]
    return ["cargo", "run", "-q", "-p", "wrt_nodes", "--bin", "bag_recorder", "--"]


def decoded_messages(path):
    """(schema, channel, message, decoded) of every message, read by mcap-ros2-support."""
    with open(path, "rb") as f:
        return list(make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages())


def start_recorder(domain, *args):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    return subprocess.Popen(
        recorder_cmd() + list(args),
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


class Peer(PeerBase):
    """An rclpy node on its own domain, with publishers, beside a recorder it does not own."""

    def __init__(self, domain):
        super().__init__(domain, "bag_test_peer", rosout=False)

    def publisher(self, cls, topic, latched=False):
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        if latched:
            qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
        return self.node.create_publisher(cls, topic, qos)

    def wait_matched(self, pubs, recorder, timeout=30):
        def running():
            assert recorder.poll() is None, recorder.communicate()[1]

        self.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in pubs),
            "the recorder's subscription to every topic",
            timeout,
            alive=running,
        )


def stop(recorder, sig=signal.SIGINT):
    recorder.send_signal(sig)
    out, err = recorder.communicate(timeout=30)
    return out, err


def rosbags_hash(type_name):
    """rosbags' RIHS01 hash of a Kilted type, or of a wrt_msgs type from its .msg text."""
    store = get_typestore(Stores.ROS2_KILTED)
    pkg, _, name = type_name.split("/")
    if pkg == "wrt_msgs":
        for f in (ROOT / "msgs/msg").glob("*.msg"):
            store.register(get_types_from_msg(f.read_text(), f"wrt_msgs/msg/{f.stem}"))
    return store.hash_rihs01(type_name)


def joint_state(i):
    js = copy.deepcopy(examples()["sensor_msgs/msg/JointState"])
    js.header.stamp.sec = 1000 + i
    js.position = [float(i) + 0.5 * k for k in range(len(js.position))]
    return js


def test_recorded_bag_decodes_in_rosbags_and_mcap_ros2(tmp_path, dds_domain):
    ex = examples()
    defs = tmp_path / "defs" / "geometry_msgs" / "msg"
    defs.mkdir(parents=True)
    shutil.copy(Path(sys.prefix) / "share/geometry_msgs/msg/Twist.msg", defs)
    bag = tmp_path / "bag"
    topics = {
        "/wam/joint_states": "sensor_msgs/msg/JointState",
        "/wrt/pose_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
        "/wrt/initial_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
        "/wrt/belief": "wrt_msgs/msg/Belief",
        "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
        "/chatter": "std_msgs/msg/String",
        "/cmd_twist": "geometry_msgs/msg/Twist",
    }
    peer = Peer(dds_domain)
    try:
        # Published before the recorder exists: only a transient-local reader gets it.
        latched = peer.publisher(type(ex["geometry_msgs/msg/PoseWithCovarianceStamped"]),
                                 "/wrt/initial_estimate", latched=True)
        initial = ex["geometry_msgs/msg/PoseWithCovarianceStamped"]
        latched.publish(initial)
        rec = start_recorder(
            dds_domain, "--output", str(bag), "--topics", ",".join(topics),
            "--definitions", str(tmp_path / "defs"),
        )
        try:
            pubs = {
                "/wam/joint_states": peer.publisher(type(ex["sensor_msgs/msg/JointState"]),
                                                    "/wam/joint_states"),
                "/wrt/pose_estimate": peer.publisher(type(initial), "/wrt/pose_estimate"),
                "/wrt/belief": peer.publisher(Belief, "/wrt/belief"),
                "/wrt/contact_observation": peer.publisher(ContactObservation,
                                                           "/wrt/contact_observation"),
                "/chatter": peer.publisher(String, "/chatter"),
                "/cmd_twist": peer.publisher(Twist, "/cmd_twist"),
            }
            peer.wait_matched(list(pubs.values()) + [latched], rec)
            sent = {t: [] for t in topics}
            sent["/wrt/initial_estimate"].append(initial)
            for i in range(20):
                values = {
                    "/wam/joint_states": joint_state(i),
                    "/wrt/pose_estimate": copy.deepcopy(initial),
                    "/wrt/belief": ex["wrt_msgs/msg/Belief"],
                    "/wrt/contact_observation": ex["wrt_msgs/msg/ContactObservation"],
                    "/chatter": String(data=f"hello {i}"),
                    "/cmd_twist": Twist(linear=Vector3(x=float(i)), angular=Vector3(z=-1.0)),
                }
                values["/wrt/pose_estimate"].header.stamp.sec = 2000 + i
                for t, v in values.items():
                    pubs[t].publish(v)
                    sent[t].append(v)
                peer.ex.spin_once(timeout_sec=0.005)
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                peer.ex.spin_once(timeout_sec=0.05)
            advertised = {
                t: {str(i.topic_type_hash) for i in peer.node.get_publishers_info_by_topic(t)}
                for t in topics
            }
            # The recorder's readers (the only subscriptions here) advertise it too.
            advertised_by_recorder = {
                t: {str(i.topic_type_hash) for i in peer.node.get_subscriptions_info_by_topic(t)}
                for t in topics
            }
            out, err = stop(rec)
            assert rec.returncode == 0, err
        finally:
            if rec.poll() is None:
                rec.kill()
                rec.wait()
    finally:
        peer.close()

    assert "bag_recorder: 121 messages" in out, out + err
    expected_hashes = {t: rosbags_hash(ty) for t, ty in topics.items()}
    assert all(h.startswith("RIHS01_") for h in expected_hashes.values()), expected_hashes
    assert advertised == {t: {h} for t, h in expected_hashes.items()}
    assert advertised_by_recorder == {t: {h} for t, h in expected_hashes.items()}
    assert sorted(p.name for p in bag.iterdir()) == ["bag_0.mcap", "metadata.yaml"]

    with AnyReader([bag]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == topics
        assert {c.topic: c.msgcount for c in reader.connections} == {
            t: len(v) for t, v in sent.items()
        }
        # metadata.yaml's type_description_hash, as rosbags reads it.
        assert {c.topic: c.digest for c in reader.connections} == expected_hashes
        got = {t: [] for t in topics}
        for conn, _, raw in reader.messages():
            got[conn.topic].append(plain(reader.deserialize(raw, conn.msgtype)))
        for t in topics:
            assert got[t] == [plain(v) for v in sent[t]], t

    decoded = {t: [] for t in topics}
    stamps = []
    for _, channel, message, ros_msg in decoded_messages(bag / "bag_0.mcap"):
        decoded[channel.topic].append(plain(ros_msg))
        assert "reliability: reliable" in channel.metadata["offered_qos_profiles"]
        assert channel.metadata["topic_type_hash"] == expected_hashes[channel.topic]
        if channel.topic == "/wam/joint_states":
            stamps.append(message.publish_time)
            assert message.log_time > 1_600_000_000 * 10**9
    for t in topics:
        assert decoded[t] == [plain(v) for v in sent[t]], t
    # Publish time is the header stamp (nanosec 250 ms in the example header).
    assert stamps == [(1000 + i) * 10**9 + 250_000_000 for i in range(20)]


def test_sigkill_keeps_the_closed_chunks_and_reindex_restores_the_bag(tmp_path, dds_domain):
    bag = tmp_path / "crash"
    chunk = 10
    total = 95
    peer = Peer(dds_domain)
    try:
        # Chunks close only by count here, so the promise is exact: every full chunk of 10.
        rec = start_recorder(
            dds_domain, "--output", str(bag), "--topics", "/wam/joint_states",
            "--ros-args", "-p", f"chunk_messages:={chunk}", "-p", "chunk_interval:=1000.0",
        )
        try:
            pub = peer.publisher(type(joint_state(0)), "/wam/joint_states")
            peer.wait_matched([pub], rec)
            for i in range(total):
                pub.publish(joint_state(i))
                peer.ex.spin_once(timeout_sec=0.002)
            end = time.monotonic() + 1.5
            while time.monotonic() < end:
                peer.ex.spin_once(timeout_sec=0.05)
            rec.kill()
            rec.wait(timeout=10)
        finally:
            if rec.poll() is None:
                rec.kill()
                rec.wait()
    finally:
        peer.close()

    mcap_file = bag / "crash_0.mcap"
    assert not (bag / "metadata.yaml").exists()
    positions = []
    with open(mcap_file, "rb") as f:
        try:
            for _, channel, message in NonSeekingReader(f).iter_messages(log_time_order=False):
                assert channel.topic == "/wam/joint_states"
                positions.append(message.publish_time)
        except EndOfFile:
            pass  # the file of a killed recorder ends without the summary and footer
    promised = total - total % chunk
    assert len(positions) == promised
    assert positions == [(1000 + i) * 10**9 + 250_000_000 for i in range(promised)]

    out = subprocess.run(
        recorder_cmd() + ["--reindex", str(bag)], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    assert f"reindexed {promised} messages" in out.stdout
    with AnyReader([bag]) as reader:
        (conn,) = reader.connections
        assert conn.msgcount == promised
        got = [plain(reader.deserialize(raw, conn.msgtype)) for _, _, raw in reader.messages()]
    assert got == [plain(joint_state(i)) for i in range(promised)]
    assert len(decoded_messages(mcap_file)) == promised


def test_sigterm_finishes_the_bag_too(tmp_path, dds_domain):
    bag = tmp_path / "term"
    peer = Peer(dds_domain)
    try:
        rec = start_recorder(dds_domain, "--output", str(bag), "--topics", "/chatter")
        try:
            pub = peer.publisher(String, "/chatter")
            peer.wait_matched([pub], rec)
            for i in range(5):
                pub.publish(String(data=f"bye {i}"))
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                peer.ex.spin_once(timeout_sec=0.05)
            _, err = stop(rec, signal.SIGTERM)
            assert rec.returncode == 0, err
        finally:
            if rec.poll() is None:
                rec.kill()
                rec.wait()
    finally:
        peer.close()
    with AnyReader([bag]) as reader:
        (conn,) = reader.connections
        assert (conn.topic, conn.msgtype, conn.msgcount) == ("/chatter", "std_msgs/msg/String", 5)
        got = [reader.deserialize(raw, conn.msgtype).data for _, _, raw in reader.messages()]
    assert got == [f"bye {i}" for i in range(5)]


def test_rosout_records_with_the_shipped_log_definition(tmp_path, dds_domain):
    bag = tmp_path / "rosout"
    peer = Peer(dds_domain)
    try:
        rec = start_recorder(dds_domain, "--output", str(bag), "--topics", "/rosout")
        try:
            deadline = time.monotonic() + 30
            while peer.node.count_subscribers("/rosout") == 0:
                assert time.monotonic() < deadline, "the recorder did not subscribe to /rosout"
                assert rec.poll() is None, rec.communicate()[1]
                peer.ex.spin_once(timeout_sec=0.05)
            for i in range(3):
                peer.node.get_logger().warning(f"into the bag {i}")
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                peer.ex.spin_once(timeout_sec=0.05)
            _, err = stop(rec)
            assert rec.returncode == 0, err
        finally:
            if rec.poll() is None:
                rec.kill()
                rec.wait()
    finally:
        peer.close()
    with AnyReader([bag]) as reader:
        (conn,) = reader.connections
        assert (conn.topic, conn.msgtype) == ("/rosout", "rcl_interfaces/msg/Log")
        logs = [reader.deserialize(raw, conn.msgtype) for _, _, raw in reader.messages()]
    ours = [(m.msg, m.level, m.name) for m in logs if m.msg.startswith("into the bag")]
    assert ours == [(f"into the bag {i}", 30, "bag_test_peer") for i in range(3)]
