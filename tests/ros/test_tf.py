"""What RViz and Foxglove read from the nodes: /robot_description, /tf and /tf_static.

sim_arm (driven as in test_sim_arm.py) publishes the URDF it simulates (transient local), the
frames of its fixed joints once on /tf_static and those of its moving joints on /tf with every
joint state, stamped alike. From rclpy the test composes the frames from the base to the tool
link and compares them with /wam/pose of the same stamp, at home and where a command left the
arm; every link of the URDF is a child frame exactly once; a subscriber that joins late gets
the description, equal to the file. The hidden true pose is a frame only with sim_arm's debug
parameter on. The belief_estimator publishes the most likely pose w*(b) as wrt/object_estimate,
the pose /wrt/belief names with the same stamp, after the prior and after an update, and again
(freshly stamped) while the belief stays as it is.
"""

import math
import xml.etree.ElementTree as ET

import pytest
import test_sim_arm as sim
from bench_estimator_latency import PRIOR, READINGS, command_msg, contact_msg, estimate_msg
from conftest import ROOT
from peer import LATCHED, exe, expectation
from peer import Peer as PeerBase
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from wrt_msgs.msg import Belief, ContactObservation, TrajectoryCommand

URDF = ROOT / "assets/urdf/wam7_bh8.urdf"
BASE = "wam/base_link"
TOOL = "bhand/tool_link"
TRUE_FRAME = "sim/object_true"
ESTIMATE_FRAME = "wrt/object_estimate"
# tf2_ros's listener QoS (what RViz subscribes with).
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
TF_STATIC_QOS = QoSProfile(
    depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def expected():
    return expectation("WRT_SIM_ARM_EXPECT", "sim_arm_expect", ["handle_grasp"] + sim.ARGS)


def urdf_links():
    """The URDF's links and its root (the link no joint has as its child)."""
    root = ET.parse(URDF).getroot()
    links = [link.get("name") for link in root.findall("link")]
    children = {j.find("child").get("link") for j in root.findall("joint")}
    roots = [name for name in links if name not in children]
    assert len(roots) == 1, roots
    return links, roots[0]


def stamp_ns(stamp):
    return stamp.sec * 10**9 + stamp.nanosec


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def rotate(q, v):
    x, y, z, _ = qmul(qmul(q, (*v, 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def compose(a, b):
    """(translation, quaternion) of a * b."""
    (ta, qa), (tb, qb) = a, b
    r = rotate(qa, tb)
    return (tuple(ta[i] + r[i] for i in range(3)), qmul(qa, qb))


def as_pair(t):
    tr, q = t.translation, t.rotation
    return (tr.x, tr.y, tr.z), (q.x, q.y, q.z, q.w)


def chain(transforms, frame, root):
    """`frame` in `root` composed through the parents `transforms` names, and the frames passed."""
    parent = {t.child_frame_id: t for t in transforms}
    out, passed = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)), []
    while frame != root:
        assert frame in parent, f"{frame} has no parent frame on /tf or /tf_static"
        t = parent[frame]
        out = compose(as_pair(t.transform), out)
        passed.append(frame)
        frame = t.header.frame_id
    return out, passed


def assert_same_pose(got, pose):
    (t, q) = got
    p, o = pose.position, pose.orientation
    assert max(abs(t[0] - p.x), abs(t[1] - p.y), abs(t[2] - p.z)) < TOLERANCE, (t, p)
    want = (o.x, o.y, o.z, o.w)
    # q and -q are the same rotation.
    dot = abs(sum(a * b for a, b in zip(q, want)))
    assert abs(dot - 1.0) < TOLERANCE, (q, want)


class ArmPeer(sim.Peer):
    """test_sim_arm's executive, also reading the tf topics."""

    def __init__(self, domain, extra_args=()):
        super().__init__(domain, extra_args)
        self.tf, self.tf_static, self.descriptions = [], [], []
        self.node.create_subscription(TFMessage, "/tf", self.tf.append, TF_QOS)
        self.node.create_subscription(TFMessage, "/tf_static", self.tf_static.append, TF_STATIC_QOS)

    def tf_at(self, stamp):
        """The /tf message stamped `stamp` (the transforms of one joint state)."""
        want = stamp_ns(stamp)
        found = [m for m in self.tf if m.transforms and stamp_ns(m.transforms[0].header.stamp) == want]
        return found[0] if found else None

    def check_tool_frame(self, links, root):
        """The newest /wam/pose that has its /tf: the tool frame composed from the base matches it,
        and every link is a child frame exactly once. Returns the pose."""
        self.spin_until(
            lambda: any(self.tf_at(p.header.stamp) for p in self.poses[-20:]), "a /tf with a /wam/pose's stamp"
        )
        pose = next(p for p in reversed(self.poses) if self.tf_at(p.header.stamp))
        moving = self.tf_at(pose.header.stamp)
        assert all(stamp_ns(t.header.stamp) == stamp_ns(pose.header.stamp) for t in moving.transforms)
        transforms = list(moving.transforms) + list(self.tf_static[-1].transforms)
        children = [t.child_frame_id for t in transforms]
        assert sorted(children) == sorted(set(links) - {root}), children
        got, passed = chain(transforms, TOOL, pose.header.frame_id)
        assert passed[0] == TOOL and len(passed) == 10, passed
        assert_same_pose(got, pose.pose)
        return pose


def test_sim_arm_frames_and_description(dds_domain, expected):
    links, root = urdf_links()
    assert root == BASE
    peer = ArmPeer(dds_domain)
    try:
        # One latched message holds every fixed frame.
        peer.spin_until(lambda: peer.tf_static and len(peer.tf) >= 3, "/tf_static and /tf")
        assert len(peer.tf_static) == 1
        statics = peer.tf_static[0].transforms
        assert len({t.child_frame_id for t in statics}) == len(statics)
        assert all(t.header.frame_id in links for t in statics)

        # At home.
        at_home = peer.check_tool_frame(links, root)
        assert list(peer.joints[-1].position) == [0.0, 0.6, 0.0, 1.9, 0.0, 0.64, 0.0]

        # Where a command left the arm: the stop the answer reports.
        peer.spin_until(lambda: peer.command_pub.get_subscription_count() > 0, "the node's subscription")
        peer.command_pub.publish(sim.command_msg(7, expected))
        peer.spin_until(lambda: peer.contacts, "the contact observation")
        peer.spin_until(
            lambda: list(peer.joints[-1].position) == expected["joint_positions"], "joint states at the stop"
        )
        peer.poses.clear()
        peer.tf.clear()
        moved = peer.check_tool_frame(links, root)
        assert abs(moved.pose.position.z - at_home.pose.position.z) > 0.01

        # The description, read by a subscriber that joins now: the file sim_arm simulates.
        peer.node.create_subscription(String, "/robot_description", peer.descriptions.append, LATCHED)
        peer.spin_until(lambda: peer.descriptions, "the latched /robot_description")
        assert peer.descriptions[0].data == URDF.read_text()

        # No true pose without the debug parameter.
        assert not [t for m in peer.tf for t in m.transforms if t.child_frame_id == TRUE_FRAME]
        code, err = peer.stop()
        assert code == 0, err
        # /tf is one of the state topics the summary counts.
        assert "/wam/pose and /tf (message number@stamp" in err, err
    finally:
        peer.close()


def test_the_true_pose_frame_only_on_request(dds_domain):
    peer = ArmPeer(dds_domain, ["-p", "debug_true_pose_frame:=true"])
    try:
        frames = lambda: [t for m in peer.tf for t in m.transforms if t.child_frame_id == TRUE_FRAME]  # noqa: E731
        peer.spin_until(lambda: frames(), f"{TRUE_FRAME} on /tf")
        t = frames()[-1]
        assert t.header.frame_id == BASE
        # The given true pose of sim.ARGS, on the table plane of the frame (z = 0).
        (tr, q) = as_pair(t.transform)
        assert (tr[0], tr[1], tr[2]) == (0.66, 0.01, 0.0)
        assert abs(2 * math.atan2(q[2], q[3]) - 0.05) < 1e-12 and q[0] == q[1] == 0.0
        assert not [s for m in peer.tf_static for s in m.transforms if s.child_frame_id == TRUE_FRAME]
    finally:
        peer.close()


class EstimatorPeer(PeerBase):
    """rclpy as the vision and the executive beside a belief_estimator (probe backend)."""

    def __init__(self, domain):
        cmd = exe("WRT_BELIEF_ESTIMATOR", "belief_estimator") + [
            "--ros-args", "--params-file", "config/belief_estimator.yaml",
        ]
        super().__init__(domain, "wrt_tf_peer", procs=[("belief_estimator", cmd)])
        self.beliefs, self.tf = [], []
        n = self.node
        n.create_subscription(Belief, "/wrt/belief", self.beliefs.append, LATCHED)
        n.create_subscription(TFMessage, "/tf", self.tf.append, TF_QOS)
        self.estimate_pub = n.create_publisher(type(estimate_msg()), "/wrt/initial_estimate", LATCHED)
        self.command_pub = n.create_publisher(TrajectoryCommand, "/wrt/trajectory_command", 10)
        self.contact_pub = n.create_publisher(ContactObservation, "/wrt/contact_observation", 10)

    def frames(self):
        return [t for m in self.tf for t in m.transforms if t.child_frame_id == ESTIMATE_FRAME]

    def frame_of(self, belief):
        """The estimate frame with the stamp of `belief`, checked against its most likely pose."""
        want = stamp_ns(belief.header.stamp)
        self.spin_until(
            lambda: any(stamp_ns(t.header.stamp) == want for t in self.frames()), f"{ESTIMATE_FRAME} of a belief"
        )
        t = next(t for t in self.frames() if stamp_ns(t.header.stamp) == want)
        assert t.header.frame_id == belief.header.frame_id == BASE
        (tr, q) = as_pair(t.transform)
        p = belief.most_likely_pose
        assert abs(tr[0] - p.x) < TOLERANCE and abs(tr[1] - p.y) < TOLERANCE and tr[2] == 0.0
        assert q[0] == q[1] == 0.0
        assert abs(math.remainder(2 * math.atan2(q[2], q[3]) - p.theta, math.tau)) < TOLERANCE
        return t


def test_the_estimate_frame_is_the_most_likely_pose(dds_domain):
    peer = EstimatorPeer(dds_domain)
    try:
        pubs = (peer.estimate_pub, peer.command_pub, peer.contact_pub)
        peer.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs), "the estimator's subscriptions")
        # The command first, as the executive sends it before the arm answers.
        peer.command_pub.publish(command_msg(1, READINGS[0][0]))
        peer.estimate_pub.publish(estimate_msg())
        peer.spin_until(lambda: any(b.command_id == 0 for b in peer.beliefs), "the prior's belief")
        prior = next(b for b in peer.beliefs if b.command_id == 0)
        assert (prior.most_likely_pose.x, prior.most_likely_pose.y) == pytest.approx(PRIOR[:2], abs=0.02)
        first = peer.frame_of(prior)

        # While the belief stays, the frame goes out again with a later stamp and the same pose.
        peer.spin_until(
            lambda: any(stamp_ns(t.header.stamp) > stamp_ns(first.header.stamp) for t in peer.frames()),
            "the estimate frame again",
            timeout=5.0,
        )
        again = next(t for t in peer.frames() if stamp_ns(t.header.stamp) > stamp_ns(first.header.stamp))
        assert as_pair(again.transform) == as_pair(first.transform)

        # An update moves the frame with the belief.
        peer.contact_pub.publish(contact_msg(1, READINGS[0][1]))
        peer.spin_until(lambda: any(b.command_id == 1 for b in peer.beliefs), "the updated belief")
        updated = next(b for b in peer.beliefs if b.command_id == 1)
        peer.frame_of(updated)
        code, _, err = peer.stop("belief_estimator")
        assert code == 0, err
    finally:
        peer.close()
