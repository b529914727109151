"""The sim_arm node (nodes/src/bin/sim_arm.rs) driven from rclpy.

rclpy plays the executive: it reads the vision stand-in's estimate and the joint states, sends a
trajectory command whose joint via-points come from the sim_arm_expect example (the same
parameters give the same hidden pose and noise) and checks that the contact observation is
exactly what the library computes; it sends a bad command (a warning on /rosout, nothing moves,
the node keeps answering), calls /wam/go_home and /sim_arm/reset with timeouts, and checks that
ROS tools see the node's topics, types and services and that SIGINT stops it cleanly.
"""

import math
import os
import signal
import subprocess

import pytest
from conftest import ROOT
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from peer import LATCHED, exe, expectation, finished
from peer import Peer as PeerBase
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectoryPoint
from wrt_msgs.msg import ContactObservation, TrajectoryCommand

NODE = "sim_arm"
WAM_JOINTS = [
    "wam/base_yaw_joint",
    "wam/shoulder_pitch_joint",
    "wam/shoulder_yaw_joint",
    "wam/elbow_pitch_joint",
    "wam/wrist_yaw_joint",
    "wam/wrist_pitch_joint",
    "wam/palm_yaw_joint",
]
# A hidden pose near the estimate: the handle grasp touches it on its way.
ARGS = [
    "--ros-args",
    "--params-file",
    "config/sim_arm.yaml",
    "-p",
    "sample_seed:=-1",
    "-p",
    "true_x:=0.66",
    "-p",
    "true_y:=0.01",
    "-p",
    "true_theta:=0.05",
    "-p",
    "level:=2",
    "-p",
    "noise_seed:=4",
]


@pytest.fixture(scope="module")
def expected():
    return expectation("WRT_SIM_ARM_EXPECT", "sim_arm_expect", ["handle_grasp"] + ARGS)


class Peer(PeerBase):
    """An rclpy node beside a running sim_arm process."""

    def __init__(self, domain, extra_args=()):
        # Fast playback: the test waits for the answer, not for a realistic motion.
        args = [*ARGS, "-p", "joint_speed:=20.0", "-p", "joint_state_rate_hz:=100.0", *extra_args]
        cmd = exe("WRT_SIM_ARM", "sim_arm") + args
        super().__init__(domain, "wrt_test_executive", procs=[(NODE, cmd)])
        self.joints, self.hand, self.poses, self.estimates, self.contacts = [], [], [], [], []
        n = self.node
        n.create_subscription(JointState, "/wam/joint_states", self.joints.append, 10)
        n.create_subscription(JointState, "/bhand/joint_states", self.hand.append, 10)
        n.create_subscription(PoseStamped, "/wam/pose", self.poses.append, 10)
        n.create_subscription(
            PoseWithCovarianceStamped, "/wrt/initial_estimate", self.estimates.append, LATCHED
        )
        n.create_subscription(
            ContactObservation, "/wrt/contact_observation", self.contacts.append, 10
        )
        self.command_pub = n.create_publisher(TrajectoryCommand, "/wrt/trajectory_command", 10)

    @property
    def proc(self):
        """The node's process."""
        return self.procs[NODE]

    def warnings(self):
        return super().warnings(NODE)

    def call(self, name, timeout=None):
        """A Trigger call. The first reply to a new client can take about 3 s, so an attempt
        waits 10 s: retrying sooner would run a reset twice."""
        return super().call(Trigger, name, Trigger.Request(), attempt=10.0, timeout=timeout)

    def stop(self, sig=signal.SIGINT):
        code, _, err = super().stop(NODE, sig)
        return code, err


@pytest.fixture
def peer_factory(dds_domain):
    peers = []

    def make(extra_args=()):
        p = Peer(dds_domain, extra_args)
        peers.append(p)
        return p

    yield make
    for p in peers:
        p.close()


def command_msg(command_id, want):
    m = TrajectoryCommand()
    m.header.frame_id = "wam/base_link"
    m.command_id = command_id
    m.wrt_name = want["wrt"]
    m.estimated_pose.x, m.estimated_pose.y, m.estimated_pose.theta = want["estimate"]
    m.trajectory.joint_names = want["joint_names"]
    m.trajectory.points = [JointTrajectoryPoint(positions=p) for p in want["points"]]
    m.guarded = True
    m.close_hand = want["close_hand"]
    return m


def test_joint_states_command_answer_bad_input_and_go_home(peer_factory, expected):
    peer = peer_factory()
    # The vision stand-in: the level's covariance around the scene's nominal pose (latched).
    peer.spin_until(lambda: peer.estimates, "the initial estimate")
    est = peer.estimates[-1]
    assert est.pose.pose.position.x == expected["estimate"][0]
    assert math.isclose(est.pose.covariance[0], 0.03**2, rel_tol=1e-12)
    assert math.isclose(est.pose.covariance[35], math.radians(9.0) ** 2, rel_tol=1e-12)

    # Joint states stream at the rate, idle too: the 7 WAM joints by URDF name, finite.
    peer.spin_until(lambda: len(peer.joints) >= 3 and peer.hand and peer.poses, "joint states")
    js = peer.joints[-1]
    assert list(js.name) == WAM_JOINTS
    assert len(js.position) == 7 and all(math.isfinite(v) for v in js.position)
    assert "bhand/finger_1/prox_joint" in peer.hand[-1].name
    assert len(peer.hand[-1].name) == len(peer.hand[-1].position) == 8
    assert peer.poses[-1].header.frame_id == "wam/base_link"

    peer.spin_until(lambda: peer.command_pub.get_subscription_count() > 0, "the node's subscription")

    # Bad input first: a NaN joint is a warning, nothing moves, no answer.
    bad = command_msg(1, expected)
    bad.trajectory.points[0].positions[3] = float("nan")
    peer.command_pub.publish(bad)
    peer.spin_until(
        lambda: any("is NaN" in w and "ignored" in w for w in peer.warnings()), "the NaN warning"
    )
    mismatched = command_msg(2, expected)
    mismatched.trajectory.points[1].positions = mismatched.trajectory.points[1].positions[:5]
    peer.command_pub.publish(mismatched)
    peer.spin_until(
        lambda: any("7 trajectory.joint_names but 5 trajectory.points[1].positions" in w for w in peer.warnings()),
        "the length warning",
    )
    assert not peer.contacts

    # The good command: the answer is exactly the library's.
    peer.command_pub.publish(command_msg(7, expected))
    peer.spin_until(lambda: peer.contacts, "the contact observation")
    c = peer.contacts[-1]
    assert c.command_id == 7
    assert c.outcome == expected["outcome"] == ContactObservation.OUTCOME_CONTACT
    assert c.waypoint_index == expected["waypoint_index"]
    assert list(c.joint_names) == WAM_JOINTS
    assert list(c.joint_positions) == expected["joint_positions"]
    assert list(c.sensor_names) == expected["sensor_names"]
    assert list(c.touched) == expected["touched"]
    assert list(c.forces) == expected["forces"]
    assert list(c.finger_angles) == expected["finger_angles"]
    assert c.header.frame_id == "wam/base_link"
    # The joint states moved and ended where the answer says the arm stopped.
    peer.spin_until(
        lambda: list(peer.joints[-1].position) == expected["joint_positions"],
        "joint states at the stop",
    )

    # Back home through the service (with a timeout), then the joint states are at home.
    reply = peer.call("/wam/go_home")
    assert reply.success, reply.message
    home = [0.0, 0.6, 0.0, 1.9, 0.0, 0.64, 0.0]
    peer.spin_until(lambda: list(peer.joints[-1].position) == home, "joint states at home")

    # A new trial: the given pose again, the estimate republished.
    seen = len(peer.estimates)
    reply = peer.call("/sim_arm/reset")
    assert reply.success and "trial 1" in reply.message, reply.message
    peer.spin_until(lambda: len(peer.estimates) > seen, "the republished estimate")

    code, err = peer.stop()
    assert code == 0, err
    assert "shutting down" in err


def test_ros_tools_see_the_topics_types_and_services(peer_factory):
    peer = peer_factory(["-r", "/wam/pose:=/wam/tool_pose"])
    n = peer.node
    peer.spin_until(
        lambda: (NODE, "/") in n.get_node_names_and_namespaces(), "the node in the graph"
    )
    want_pubs = {
        "/wam/joint_states": "sensor_msgs/msg/JointState",
        "/bhand/joint_states": "sensor_msgs/msg/JointState",
        "/wam/tool_pose": "geometry_msgs/msg/PoseStamped",  # remapped
        "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
        "/wrt/initial_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
    }
    want_subs = {"/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand"}
    want_srvs = {"/wam/go_home": "std_srvs/srv/Trigger", "/sim_arm/reset": "std_srvs/srv/Trigger"}

    def has(found, want):
        got = dict((name, types) for name, types in found)
        return all(t in got.get(name, []) for name, t in want.items())

    peer.spin_until(
        lambda: has(n.get_publisher_names_and_types_by_node(NODE, "/"), want_pubs)
        and has(n.get_subscriber_names_and_types_by_node(NODE, "/"), want_subs)
        and has(n.get_service_names_and_types_by_node(NODE, "/"), want_srvs),
        "the node's topics, services and types",
    )
    code, err = peer.stop(signal.SIGTERM)
    assert code == 0, err
    assert "Terminate: shutting down" in err


def test_bad_parameters_are_a_clear_error(dds_domain):
    env = dict(os.environ, ROS_DOMAIN_ID=str(dds_domain))
    helped = finished("WRT_SIM_ARM", "sim_arm", ["--help"], env)
    assert helped.returncode == 0 and "joint_state_rate_hz" in helped.stdout
    for args, needle in [
        (["--ros-args", "-p", "level:=5"], "level"),
        (["--ros-args", "-p", "object:=cup"], "cup"),
        (["--ros-args", "-p", "sample_seed:=-1", "-p", "true_x:=1.9"], "true pose"),
    ]:
        out = finished("WRT_SIM_ARM", "sim_arm", args, env)
        assert out.returncode != 0
        assert needle in out.stderr, out.stderr


COARSE_TABLES = """
[relative]
x = { resolution = 0.01, half_extent = 0.01 }
y = { resolution = 0.01, half_extent = 0.01 }
theta = { resolution = 0.05, half_extent = 0.05 }
[observation]
position_quantum = 0.001
angle_quantum = 0.01
[sensor]
sigma = [0.004, 0.004, 0.004, 0.05, 0.05, 0.05]
sensors = 10
error_rate = 0.02
cutoff = 5.0
failed_likelihood = 0.01
"""


def test_the_arm_estimator_updates_from_sim_arms_answer(peer_factory, expected, tmp_path):
    """The chain of a real episode: sim_arm's vision stand-in is the estimator's prior, and the
    estimator (model arm, coarse 3^3 tables built on start) updates on sim_arm's answer."""
    from wrt_msgs.msg import Belief

    tables = tmp_path / "tables.toml"
    tables.write_text(COARSE_TABLES)
    peer = peer_factory(["-p", f"tables:={tables}"])
    env = dict(os.environ, ROS_DOMAIN_ID=str(peer.domain))
    estimator = subprocess.Popen(
        exe("WRT_BELIEF_ESTIMATOR", "belief_estimator")
        + [
            "--ros-args",
            "--params-file",
            "config/belief_estimator.yaml",
            "-p",
            "model:=arm",
            "-p",
            f"tables:={tables}",
            "-p",
            f"tables_cache:={tmp_path / 'cache'}",
        ],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        beliefs = []
        peer.node.create_subscription(Belief, "/wrt/belief", beliefs.append, LATCHED)
        # The prior comes from sim_arm's latched estimate, whoever started first.
        peer.spin_until(lambda: beliefs, "the prior from sim_arm's estimate", timeout=120)
        prior = beliefs[-1].entropy
        peer.spin_until(
            lambda: peer.command_pub.get_subscription_count() >= 2, "both nodes' subscriptions"
        )
        peer.command_pub.publish(command_msg(11, expected))
        peer.spin_until(lambda: peer.contacts, "sim_arm's answer")
        assert peer.contacts[-1].outcome == expected["outcome"]
        peer.spin_until(lambda: beliefs[-1].entropy < prior, "the estimator's update")
        assert math.isclose(sum(beliefs[-1].probabilities) + beliefs[-1].failed_probability, 1.0)
        estimator.send_signal(signal.SIGINT)
        _, err = estimator.communicate(timeout=15)
        assert estimator.returncode == 0, err
        assert "table of handle_grasp: built" in err, err
        assert "belief updated from command 11" in err, err
    finally:
        if estimator.poll() is None:
            estimator.kill()
            estimator.wait()
