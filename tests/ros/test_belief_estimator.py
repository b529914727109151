"""The belief_estimator node (nodes/src/bin/belief_estimator.rs) driven from rclpy.

rclpy plays the vision node and the executive: it publishes an initial estimate, trajectory
commands and contact observations, and checks that /wrt/belief and /wrt/pose_estimate hold
exactly what the library computes for the same input (printed by the estimator_expect example),
that bad input is a warning on /rosout that leaves the belief as it was, that ROS tools see the
node, its topics and its parameters, and that SIGINT stops it cleanly.
"""

import math
import os
import signal
import time

import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from peer import LATCHED, exe, expectation, finished
from peer import Peer as PeerBase
from visualization_msgs.msg import Marker, MarkerArray
from wrt_msgs.msg import Belief, ContactObservation, TrajectoryCommand

NODE = "belief_estimator"
DEADLINE = PeerBase.deadline


@pytest.fixture(scope="module")
def expected():
    return expectation("WRT_ESTIMATOR_EXPECT", "estimator_expect")


class Peer(PeerBase):
    """An rclpy node beside a running belief_estimator process."""

    def __init__(self, domain, extra_args=()):
        args = ["--ros-args", "--params-file", "config/belief_estimator.yaml", *extra_args]
        cmd = exe("WRT_BELIEF_ESTIMATOR", "belief_estimator") + args
        super().__init__(domain, "wrt_test_peer", procs=[(NODE, cmd)])
        self.beliefs, self.poses, self.markers = [], [], []
        n = self.node
        n.create_subscription(Belief, "/wrt/belief", self.beliefs.append, LATCHED)
        n.create_subscription(
            PoseWithCovarianceStamped, "/wrt/pose_estimate", self.poses.append, LATCHED
        )
        n.create_subscription(MarkerArray, "/wrt/belief_markers", self.markers.append, LATCHED)
        # The estimator reads the vision estimate as latched (transient local) state.
        self.estimate_pub = n.create_publisher(
            PoseWithCovarianceStamped, "/wrt/initial_estimate", LATCHED
        )
        self.command_pub = n.create_publisher(TrajectoryCommand, "/wrt/trajectory_command", 10)
        self.contact_pub = n.create_publisher(ContactObservation, "/wrt/contact_observation", 10)

    @property
    def proc(self):
        """The node's process."""
        return self.procs[NODE]

    def wait_matched(self):
        pubs = [self.estimate_pub, self.command_pub, self.contact_pub]
        self.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in pubs), "the node's subscriptions"
        )

    def warnings(self):
        return super().warnings(NODE)

    def wait_warning(self, needle):
        self.spin_until(
            lambda: any(needle in w for w in self.warnings()), f"a /rosout warning with {needle!r}"
        )

    def call(self, srv_type, name, request):
        return super().call(srv_type, name, request, attempt=3.0)

    def stop(self, sig=signal.SIGINT):
        """SIGINT (or `sig`), then the node must exit (a clean shutdown: the caller checks 0)."""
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


def estimate_msg(x, y, yaw, std, covariance=None):
    m = PoseWithCovarianceStamped()
    m.header.frame_id = "wam/base_link"
    m.pose.pose.position.x = x
    m.pose.pose.position.y = y
    m.pose.pose.orientation.z = math.sin(yaw / 2)
    m.pose.pose.orientation.w = math.cos(yaw / 2)
    cov = [0.0] * 36
    cov[0], cov[7], cov[35] = std[0] ** 2, std[1] ** 2, std[2] ** 2
    m.pose.covariance = covariance if covariance is not None else cov
    return m


def command_msg(command_id, step):
    m = TrajectoryCommand()
    m.command_id = command_id
    m.wrt_name = step["wrt"]
    m.estimated_pose.x, m.estimated_pose.y, m.estimated_pose.theta = step["pose"]
    m.guarded = True
    return m


def contact_msg(command_id, distance, joint, sensor):
    m = ContactObservation()
    m.command_id = command_id
    m.outcome = ContactObservation.OUTCOME_CONTACT
    m.joint_names = [joint]
    m.joint_positions = [distance]
    m.sensor_names = [sensor]
    m.touched = [True]
    m.forces = [1.0]
    return m


def stamp(header):
    return (header.stamp.sec, header.stamp.nanosec)


def outputs_caught_up(peer):
    """Whether the latest pose estimate and markers describe the latest belief: the node
    publishes all three with one stamp, the belief first, so the other two can still be on
    their way when the belief has arrived."""
    return (
        peer.beliefs
        and peer.poses
        and peer.markers
        and stamp(peer.poses[-1].header)
        == stamp(peer.markers[-1].markers[0].header)
        == stamp(peer.beliefs[-1].header)
    )


def assert_state(peer, want):
    """The last belief, pose estimate and markers are exactly the library's numbers."""
    b, p = peer.beliefs[-1], peer.poses[-1]
    assert outputs_caught_up(peer), "the pose estimate or markers are of an older belief"
    assert b.entropy == want["entropy"]
    assert len(b.cell_indices) == want["support"] == len(b.probabilities)
    assert [b.most_likely_pose.x, b.most_likely_pose.y, b.most_likely_pose.theta] == want[
        "most_likely"
    ]
    assert b.most_likely_probability == want["most_likely_probability"]
    assert b.goal_probability == want["goal_probability"]
    assert b.failed_probability == 0.0
    assert math.isclose(sum(b.probabilities), 1.0, rel_tol=1e-12)
    q = p.pose.pose.orientation
    assert [p.pose.pose.position.x, p.pose.pose.position.y, 2 * math.atan2(q.z, q.w)] == want[
        "mean"
    ]
    c = p.pose.covariance
    assert [c[0], c[7], c[35]] == want["variance"]
    assert p.header.frame_id == b.header.frame_id == "wam/base_link"
    markers = peer.markers[-1].markers
    assert len(markers) == want["markers"]
    assert markers[0].action == Marker.DELETEALL
    assert all(m.type == Marker.SPHERE_LIST for m in markers[1:])
    assert sum(len(m.points) for m in markers) == want["spheres"]


def send_step(peer, command_id, step, joint, sensor, want, command_sent=False):
    """Publishes a command once (unless `command_sent`: the caller did), then the contact
    answering it until the belief shows the update.

    The two travel on different topics, so the contact can overtake the command (then the node
    warns of an unknown command id and keeps its belief), and it is sent again until it finds
    the command. The command is not: the commands topic is reliable, so it arrives, and a
    command sent again could arrive after its contact was answered and be remembered as pending
    anew (a later "unknown command id" warning then counted it: test_bad_input failed so once).
    """
    deadline = time.monotonic() + DEADLINE
    if not command_sent:
        peer.command_pub.publish(command_msg(command_id, step))
    while time.monotonic() < deadline:
        peer.contact_pub.publish(contact_msg(command_id, step["distance"], joint, sensor))
        try:
            peer.spin_until(
                lambda: peer.beliefs
                and peer.beliefs[-1].entropy == want["entropy"]
                and outputs_caught_up(peer),
                f"the update of command {command_id}",
                timeout=3.0,
            )
            return
        except pytest.fail.Exception:
            continue
    pytest.fail(f"no update for command {command_id}")


def test_belief_follows_the_library_and_survives_bad_input(peer_factory, expected):
    peer = peer_factory()
    joint, sensor = expected["joint"], expected["sensor"]
    pr = expected["prior"]
    peer.wait_matched()
    peer.estimate_pub.publish(estimate_msg(pr["x"], pr["y"], pr["yaw"], pr["std"]))
    peer.spin_until(lambda: outputs_caught_up(peer), "the prior's belief")
    assert_state(peer, expected["after_prior"])

    send_step(peer, 7, expected["command_7"], joint, sensor, expected["after_7"])
    assert_state(peer, expected["after_7"])

    step8 = expected["command_8"]
    peer.command_pub.publish(command_msg(8, step8))
    seen = len(peer.beliefs)
    peer.contact_pub.publish(contact_msg(999, 0.2, joint, sensor))
    peer.wait_warning("unknown command id 999")
    nan = contact_msg(8, float("nan"), joint, sensor)
    peer.contact_pub.publish(nan)
    peer.wait_warning("joint_positions[0] (probe_travel) is NaN")
    mismatched = contact_msg(8, step8["distance"], joint, sensor)
    mismatched.joint_positions = [step8["distance"], 0.1]
    peer.contact_pub.publish(mismatched)
    peer.wait_warning("1 joint_names but 2 joint_positions")
    not_pd = [0.0] * 36
    not_pd[0], not_pd[7], not_pd[35] = 1e-4, -1e-4, 1e-2
    peer.estimate_pub.publish(estimate_msg(0.6, 0.0, 0.0, pr["std"], covariance=not_pd))
    peer.wait_warning("not positive definite")
    assert all("belief unchanged" in w for w in peer.warnings()), peer.warnings()
    # Nothing new was published (a repeat of the latched sample may arrive; it is the same).
    assert all(
        b.entropy == expected["after_7"]["entropy"] for b in peer.beliefs[seen:]
    ), "bad input changed the belief"
    assert_state(peer, expected["after_7"])

    # Still answering, from the belief as it was: the next good reading gives the library's numbers.
    send_step(peer, 8, step8, joint, sensor, expected["after_8"], command_sent=True)
    assert_state(peer, expected["after_8"])

    # A late joiner gets the latest belief at once (transient local).
    late = []
    peer.node.create_subscription(Belief, "/wrt/belief", late.append, LATCHED)
    # rustdds may replay older samples of its history first; the latest must come, and last.
    peer.spin_until(
        lambda: late and late[-1].entropy == expected["after_8"]["entropy"], "the latched belief"
    )

    code, err = peer.stop()
    assert code == 0, err
    assert "shutting down" in err


def test_ros_tools_see_the_node_topics_and_parameters(peer_factory):
    peer = peer_factory(["-p", "max_markers:=20", "-r", "/wrt/belief_markers:=/rviz/markers"])
    n = peer.node
    peer.spin_until(
        lambda: (NODE, "/") in n.get_node_names_and_namespaces(), "the node in the graph"
    )
    want_pubs = {
        "/wrt/belief": "wrt_msgs/msg/Belief",
        "/wrt/pose_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
        "/rviz/markers": "visualization_msgs/msg/MarkerArray",  # remapped
    }
    want_subs = {
        "/wrt/initial_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
        "/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand",
        "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
    }

    def has(found, want):
        got = dict((name, types) for name, types in found)
        return all(t in got.get(name, []) for name, t in want.items())

    peer.spin_until(
        lambda: has(n.get_publisher_names_and_types_by_node(NODE, "/"), want_pubs)
        and has(n.get_subscriber_names_and_types_by_node(NODE, "/"), want_subs),
        "the node's topics and types",
    )

    listed = peer.call(ListParameters, f"/{NODE}/list_parameters", ListParameters.Request())
    for name in ["model", "probe_scenario", "frame_id", "max_markers", "marker_diameter"]:
        assert name in listed.result.names

    got = peer.call(
        GetParameters,
        f"/{NODE}/get_parameters",
        GetParameters.Request(names=["frame_id", "max_markers", "model"]),
    )
    assert got.values[0].string_value == "wam/base_link"  # from the params file
    assert got.values[1].integer_value == 20  # -p wins over the file
    assert got.values[2].string_value == "probe"

    def param(name, **value):
        return Parameter(name=name, value=ParameterValue(**value))

    dbl = ParameterType.PARAMETER_DOUBLE
    integer = ParameterType.PARAMETER_INTEGER
    string = ParameterType.PARAMETER_STRING
    req = SetParameters.Request(
        parameters=[
            param("marker_diameter", type=dbl, double_value=0.02),
            param("max_markers", type=integer, integer_value=-5),
            param("model", type=string, string_value="probe"),
            param("max_markers", type=dbl, double_value=3.0),
        ]
    )
    res = peer.call(SetParameters, f"/{NODE}/set_parameters", req).results
    assert res[0].successful, res[0].reason
    assert not res[1].successful and "outside" in res[1].reason, res[1].reason
    assert not res[2].successful and "read-only" in res[2].reason, res[2].reason
    assert not res[3].successful, res[3].reason
    got = peer.call(
        GetParameters,
        f"/{NODE}/get_parameters",
        GetParameters.Request(names=["marker_diameter", "max_markers"]),
    )
    assert got.values[0].double_value == 0.02
    assert got.values[1].integer_value == 20

    code, err = peer.stop(signal.SIGTERM)
    assert code == 0, err
    assert "Terminate: shutting down" in err


def test_bad_command_line_is_a_clear_error(dds_domain):
    env = dict(os.environ, ROS_DOMAIN_ID=str(dds_domain))
    helped = finished("WRT_BELIEF_ESTIMATOR", "belief_estimator", ["--help"], env)
    assert helped.returncode == 0 and "max_markers (Integer in [0, 100000]" in helped.stdout
    for args, needle in [
        (["--ros-args", "-p", "max_markers:=-3"], "max_markers"),
        (["--ros-args", "--params-file", "/nonexistent.yaml"], "/nonexistent.yaml"),
        (["--ros-args", "--bogus"], "--bogus"),
        (["--ros-args", "-p", "model:=hand"], "hand"),
        (["--ros-args", "-p", "model:=arm", "-p", "object:=cup"], "cup"),
    ]:
        out = finished("WRT_BELIEF_ESTIMATOR", "belief_estimator", args, env)
        assert out.returncode != 0
        assert needle in out.stderr, out.stderr
    env["ROS_DOMAIN_ID"] = "300"
    out = finished("WRT_BELIEF_ESTIMATOR", "belief_estimator", env=env)
    assert out.returncode != 0 and "ROS_DOMAIN_ID" in out.stderr, out.stderr
