"""The wrt_selector node (nodes/src/bin/wrt_selector.rs) driven from rclpy.

rclpy plays the other nodes: the belief_estimator (a fake belief) and the arm (the point robot of
config/demo.toml, tests/ros/probe_world.py). Then the real belief_estimator joins: an episode of
the estimator and the selector over DDS with rclpy as the arm, ROS tools listing both nodes, and
the estimator killed and restarted mid-episode (the selector aborts with a status that says so).
"""

import signal
import time

import probe_world
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from peer import LATCHED, Peer, exe
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger
from wrt_msgs.msg import Belief, ContactObservation, ExecutionStatus, TrajectoryCommand

DEADLINE = 60.0
# The selector's statuses are transient local: a late watcher gets the whole episode.
STATUS_QOS = QoSProfile(
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
RELIABLE = QoSProfile(
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
    history=HistoryPolicy.KEEP_LAST,
)
SCENARIO = probe_world.load()
# The demo's hidden true pose: the estimate is 2 cm, 3.5 cm and 6 degrees off.
TRUE_POSE = tuple(SCENARIO["true_pose"][k] for k in ("x", "y", "theta"))


class Graph(Peer):
    """An rclpy node beside node processes of this test's domain."""

    deadline = DEADLINE

    def __init__(self, domain):
        super().__init__(domain, "wrt_test_peer", watch=("wrt_selector",))
        self.statuses, self.commands, self.beliefs = [], [], []
        n = self.node
        n.create_subscription(ExecutionStatus, "/wrt/execution_status", self.statuses.append, STATUS_QOS)
        n.create_subscription(TrajectoryCommand, "/wrt/trajectory_command", self.commands.append, RELIABLE)
        n.create_subscription(Belief, "/wrt/belief", self.beliefs.append, LATCHED)
        self.contact_pub = n.create_publisher(ContactObservation, "/wrt/contact_observation", RELIABLE)

    def start_node(self, name, var, params_file, *args):
        self.start(name, exe(var, name) + ["--ros-args", "--params-file", params_file, *args])

    def start_selector(self, *params):
        args = [a for p in params for a in ("-p", p)]
        self.start_node("wrt_selector", "WRT_SELECTOR", "config/wrt_selector.yaml", *args)

    def start_estimator(self):
        self.start_node("belief_estimator", "WRT_BELIEF_ESTIMATOR", "config/belief_estimator.yaml")

    def call_start(self):
        """~/start_episode with a timeout per try and retries: a ROS 2 service replies whether
        or not its reply writer has matched this client yet (service_is_ready sees only the
        request side), so a reply sent in that window never arrives and the client re-sends."""
        return self.call(Trigger, "/wrt_selector/start_episode", Trigger.Request(), attempt=4.0)

    def answer(self, command, subscribers=1):
        """The arm's answer to `command`, once `subscribers` readers match (no fixed sleeps)."""
        self.spin_until(
            lambda: self.contact_pub.get_subscription_count() >= subscribers,
            f"{subscribers} subscribers of /wrt/contact_observation",
        )
        self.contact_pub.publish(probe_world.answer(SCENARIO, command, TRUE_POSE))

    def stop(self, name, sig=signal.SIGINT):
        return super().stop(name, sig, timeout=20)


@pytest.fixture
def graph(dds_domain):
    g = Graph(dds_domain)
    yield g
    g.close()


def point_belief(cell, command_id):
    """A belief with all its mass on one cell of the demo grid."""
    (x0, dx, nx), (y0, dy, ny), (t0, dt, nt) = probe_world.grid(SCENARIO)
    b = Belief()
    b.header.frame_id = "wam/base_link"
    b.command_id = command_id
    b.grid.origin.x, b.grid.origin.y, b.grid.origin.theta = x0, y0, t0
    b.grid.x_step, b.grid.y_step, b.grid.theta_step = dx, dy, dt
    b.grid.x_count, b.grid.y_count, b.grid.theta_count = nx, ny, nt
    b.most_likely_pose.x, b.most_likely_pose.y, b.most_likely_pose.theta = probe_world.centre(
        SCENARIO, cell
    )
    b.most_likely_probability = 1.0
    b.cell_indices = [cell]
    b.probabilities = [1.0]
    return b


def test_selector_over_dds_with_a_fake_belief_and_fake_contacts(graph):
    graph.start_selector("command_subscribers:=1")
    belief_pub = graph.node.create_publisher(Belief, "/wrt/belief", LATCHED)
    cell = probe_world.cell_of(SCENARIO, TRUE_POSE)
    belief_pub.publish(point_belief(cell, 0))
    # No autostart: nothing happens until the service is called. Until the latched belief has
    # reached the selector, the call is refused with the reason: call again.
    deadline = time.monotonic() + DEADLINE
    while not (reply := graph.call_start()).success:
        assert "no belief" in reply.message, reply.message
        assert time.monotonic() < deadline, reply.message
        time.sleep(0.5)
    graph.spin_until(lambda: graph.commands, "the first command")
    again = graph.call_start()
    assert not again.success and "running" in again.message, again.message
    c = graph.commands[0]
    # all the mass on the true cell: the goal probe is in its pre-image at once
    assert c.wrt_name == "touch_face_centre"
    got = (c.estimated_pose.x, c.estimated_pose.y, c.estimated_pose.theta)
    assert got == pytest.approx(probe_world.centre(SCENARIO, cell), abs=1e-12)
    assert list(c.trajectory.joint_names) == [probe_world.TRAVEL_JOINT]
    assert c.guarded and not c.close_hand
    graph.spin_until(lambda: graph.statuses, "a status")
    s = graph.statuses[0]
    assert (s.mode, s.command_id, s.attempt, s.done) == (ExecutionStatus.MODE_GOAL, c.command_id, 1, False)
    graph.answer(c)
    belief_pub.publish(point_belief(cell, c.command_id))
    graph.spin_until(lambda: any(s.done for s in graph.statuses), "the final status")
    final = graph.statuses[-1]
    assert final.done and final.success and final.ending == "success", final
    assert "P(G)" in final.detail
    assert len(graph.commands) == 1
    code, out, _ = graph.stop("wrt_selector")
    assert code == 0
    assert "episode done: success" in out


def test_a_missing_contact_aborts_the_episode_after_its_timeout(graph):
    graph.start_selector("command_subscribers:=1", "autostart:=true", "contact_timeout:=1.5",
                         "exit_when_done:=true")
    belief_pub = graph.node.create_publisher(Belief, "/wrt/belief", LATCHED)
    belief_pub.publish(point_belief(probe_world.cell_of(SCENARIO, TRUE_POSE), 0))
    graph.spin_until(lambda: any(s.done for s in graph.statuses), "the aborted status")
    final = graph.statuses[-1]
    assert final.ending == "aborted" and not final.success
    assert "contact_timeout" in final.detail and str(final.command_id) in final.detail, final.detail
    p = graph.procs["wrt_selector"]
    assert p.wait(timeout=20) == 1, "exit_when_done: a failed episode exits 1"


def run_episode(graph, subscribers=2, until_attempt=None):
    """The Python arm answers every command until the selector is done (or has sent
    `until_attempt` commands)."""
    answered = set()
    deadline = time.monotonic() + 3 * DEADLINE
    while time.monotonic() < deadline:
        graph.spin_until(
            lambda: any(s.done for s in graph.statuses)
            or any(c.command_id not in answered for c in graph.commands),
            "a command or the end",
            alive=(),
        )
        if any(s.done for s in graph.statuses):
            return
        for c in graph.commands:
            if c.command_id not in answered:
                if until_attempt is not None and len(answered) >= until_attempt:
                    return
                answered.add(c.command_id)
                graph.answer(c, subscribers)
    pytest.fail("the episode did not end")


def publish_estimate(graph, pub):
    graph.spin_until(lambda: pub.get_subscription_count() > 0, "the estimator's subscription",
                     alive=("wrt_selector", "belief_estimator"))
    mean, std = SCENARIO["prior"]["mean"], SCENARIO["prior"]["std"]
    m = PoseWithCovarianceStamped()
    m.header.frame_id = "wam/base_link"
    m.pose.pose.position.x, m.pose.pose.position.y = mean["x"], mean["y"]
    import math

    m.pose.pose.orientation.z = math.sin(mean["theta"] / 2)
    m.pose.pose.orientation.w = math.cos(mean["theta"] / 2)
    cov = [0.0] * 36
    cov[0], cov[7], cov[35] = std[0] ** 2, std[1] ** 2, std[2] ** 2
    m.pose.covariance = cov
    pub.publish(m)


def test_an_episode_of_the_estimator_and_the_selector_with_a_python_arm(graph):
    graph.start_estimator()
    graph.start_selector("autostart:=true", "exit_when_done:=true")
    estimate_pub = graph.node.create_publisher(
        PoseWithCovarianceStamped, "/wrt/initial_estimate", LATCHED
    )
    publish_estimate(graph, estimate_pub)
    run_episode(graph)
    final = graph.statuses[-1]
    assert final.done and final.success and final.ending == "success", final
    ongoing = graph.statuses[:-1]
    assert [s.attempt for s in ongoing] == list(range(1, len(ongoing) + 1))
    assert [s.command_id for s in ongoing] == [c.command_id for c in graph.commands]
    assert ongoing[-1].wrt_name == "touch_face_centre", "the goal probe ends it"
    assert any(s.mode == ExecutionStatus.MODE_INFORMATION for s in ongoing), "robust-ig gathers"
    # every belief after a command names it; the last one includes the last command
    graph.spin_until(lambda: graph.beliefs and graph.beliefs[-1].command_id == graph.commands[-1].command_id,
                     "the last belief", alive=())
    p = graph.procs["wrt_selector"]
    assert p.wait(timeout=20) == 0
    out = p.stdout.read()
    assert out.count("attempt ") == len(ongoing) and "episode done: success" in out, out
    code, _, err = graph.stop("belief_estimator")
    assert code == 0, err


def test_ros_tools_list_the_nodes_topics_and_types(graph):
    graph.start_estimator()
    graph.start_selector()
    n = graph.node
    graph.spin_until(
        lambda: {("wrt_selector", "/"), ("belief_estimator", "/")}
        <= set(map(tuple, n.get_node_names_and_namespaces())),
        "both nodes in the graph",
    )
    want = {
        ("wrt_selector", "pub"): {
            "/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand",
            "/wrt/execution_status": "wrt_msgs/msg/ExecutionStatus",
        },
        ("wrt_selector", "sub"): {
            "/wrt/belief": "wrt_msgs/msg/Belief",
            "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
        },
        ("belief_estimator", "pub"): {
            "/wrt/belief": "wrt_msgs/msg/Belief",
            "/wrt/pose_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
            "/wrt/belief_markers": "visualization_msgs/msg/MarkerArray",
        },
        ("belief_estimator", "sub"): {
            "/wrt/initial_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
            "/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand",
            "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
        },
    }

    def listed(node, kind):
        f = n.get_publisher_names_and_types_by_node if kind == "pub" else n.get_subscriber_names_and_types_by_node
        return {name: types for name, types in f(node, "/")}

    def all_there():
        return all(
            all(t in listed(node, kind).get(topic, []) for topic, t in topics.items())
            for (node, kind), topics in want.items()
        )

    graph.spin_until(all_there, "every topic and type")
    graph.spin_until(
        lambda: ("/wrt_selector/start_episode", ["std_srvs/srv/Trigger"])
        in n.get_service_names_and_types_by_node("wrt_selector", "/"),
        "the start_episode service",
    )
    for name in ("wrt_selector", "belief_estimator"):
        code, _, err = graph.stop(name)
        assert code == 0, err


def test_a_restarted_estimator_aborts_the_episode_with_a_clear_status(graph):
    graph.start_estimator()
    graph.start_selector("autostart:=true", "exit_when_done:=true")
    estimate_pub = graph.node.create_publisher(
        PoseWithCovarianceStamped, "/wrt/initial_estimate", LATCHED
    )
    publish_estimate(graph, estimate_pub)
    # The first command is answered and its belief arrives; the second one is left waiting.
    run_episode(graph, until_attempt=1)
    graph.spin_until(lambda: len(graph.commands) >= 2, "the second command")
    graph.stop("belief_estimator", signal.SIGKILL)
    before = len(graph.beliefs)
    graph.start_estimator()
    # The vision node sends its estimate again, once a second: the killed estimator's endpoints
    # still count for the lease time, so a match count cannot tell when the new one listens.
    deadline = time.monotonic() + DEADLINE
    while not any(s.done for s in graph.statuses):
        assert time.monotonic() < deadline, "no final status"
        if len(graph.beliefs) == before:
            publish_estimate(graph, estimate_pub)
        end = time.monotonic() + 1.0
        while time.monotonic() < end and not any(s.done for s in graph.statuses):
            graph.ex.spin_once(timeout_sec=0.05)
    final = graph.statuses[-1]
    assert final.ending == "aborted" and not final.success, final
    assert "restarted" in final.detail, final.detail
    graph.spin_until(lambda: any(b.command_id == 0 for b in graph.beliefs[before:]),
                     "the new estimator's prior", alive=())
    assert graph.procs["wrt_selector"].wait(timeout=20) == 1
    code, _, err = graph.stop("belief_estimator")
    assert code == 0, err
