"""/diagnostics from every node of the set, read from rclpy as rqt_runtime_monitor would.

The four nodes run together on the test's domain with their shipped params files (period 1 s).
rclpy checks each node's DiagnosticStatus (the name in diagnostic_updater's form, the level, the
hardware id, the keys docs/nodes.md lists), then publishes a bad trajectory command (refused by
sim_arm and the belief_estimator) and a belief on another grid (refused by the wrt_selector): each
refusing node's next report counts it and is WARN, the report after that is OK again with the
count kept. Last, the reports of each node are counted over a window: a 1 s period gives
window - 1 to window + 1 of them.
"""

import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from peer import LATCHED, Peer, exe
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from trajectory_msgs.msg import JointTrajectoryPoint
from wrt_msgs.msg import Belief, TrajectoryCommand

# The QoS /diagnostics is published with (docs/qos.md): reliable, volatile.
RELIABLE = QoSProfile(
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
    history=HistoryPolicy.KEEP_LAST,
)
PERIOD = 1.0  # diagnostics_period in the shipped config/*.yaml

NAMES = {
    "sim_arm": "sim_arm: simulated arm",
    "belief_estimator": "belief_estimator: belief",
    "wrt_selector": "wrt_selector: episode",
    "bag_recorder": "bag_recorder: recording",
}
HARDWARE = {
    "sim_arm": "simulated WAM + BH8-280",
    "belief_estimator": "none",
    "wrt_selector": "none",
    "bag_recorder": "none",
}
KEYS = {
    "sim_arm": [
        "motion", "pending commands", "commands run", "last command time (s)", "object",
        "trial", "object knocked by command", "messages refused",
        "refused on /wrt/trajectory_command", "refused on /wam/go_home",
        "refused on /sim_arm/reset",
    ],
    "belief_estimator": [
        "belief", "last command included", "pending commands", "updates",
        "last update latency (s)", "tables loaded", "WRTs", "messages refused",
        "refused on /wrt/initial_estimate", "refused on /wrt/trajectory_command",
        "refused on /wrt/contact_observation",
    ],
    "wrt_selector": [
        "episode state", "pending commands", "attempt", "last episode", "commands sent",
        "last decision latency (s)", "tables loaded", "messages refused",
        "refused on /wrt/belief", "refused on /wrt/contact_observation",
    ],
    "bag_recorder": [
        "bag", "messages recorded", "bytes recorded", "topics recorded",
        "waiting for a publisher", "not recorded", "messages refused",
    ],
}
BY_NAME = {v: k for k, v in NAMES.items()}


class Graph(Peer):
    """rclpy beside the four nodes, keeping every /diagnostics status with its arrival time."""

    deadline = 60.0

    def __init__(self, domain, bag):
        procs = [
            ("sim_arm", exe("WRT_SIM_ARM", "sim_arm")
             + ["--ros-args", "--params-file", "config/sim_arm.yaml"]),
            ("belief_estimator", exe("WRT_BELIEF_ESTIMATOR", "belief_estimator")
             + ["--ros-args", "--params-file", "config/belief_estimator.yaml"]),
            ("wrt_selector", exe("WRT_SELECTOR", "wrt_selector")
             + ["--ros-args", "--params-file", "config/wrt_selector.yaml"]),
            ("bag_recorder", exe("WRT_BAG_RECORDER", "bag_recorder")
             + ["--output", str(bag), "--ros-args", "--params-file", "config/bag_recorder.yaml"]),
        ]
        super().__init__(domain, "wrt_test_monitor", procs=procs)
        self.reports = {node: [] for node in NAMES}
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.on_array, RELIABLE)
        self.command_pub = self.node.create_publisher(
            TrajectoryCommand, "/wrt/trajectory_command", RELIABLE
        )
        # The selector reads beliefs transient local (the estimator's latest at once).
        self.belief_pub = self.node.create_publisher(Belief, "/wrt/belief", LATCHED)

    def on_array(self, msg):
        now = time.monotonic()
        assert len(msg.status) == 1, msg
        for s in msg.status:
            node = BY_NAME.get(s.name)
            assert node is not None, f"unknown status name {s.name!r}"
            self.reports[node].append((now, s))

    def latest(self, node):
        return self.reports[node][-1][1]

    def next_report(self, node, what):
        """The first report of `node` arriving after this call."""
        seen = len(self.reports[node])
        self.spin_until(lambda: len(self.reports[node]) > seen, f"a report of {node} ({what})")
        return self.reports[node][seen][1]


def values(status):
    return {kv.key: kv.value for kv in status.values}


def bad_command():
    """A command whose joint names repeat: wire::check_command refuses it in both readers."""
    c = TrajectoryCommand()
    c.command_id = 77
    c.wrt_name = "handle_grasp"
    c.trajectory.joint_names = ["wam/base_yaw_joint", "wam/base_yaw_joint"]
    c.trajectory.points = [JointTrajectoryPoint(positions=[0.0, 0.0])]
    return c


def off_grid_belief():
    """A belief on a one-cell grid, not the selector's models' grid: refused."""
    b = Belief()
    b.header.frame_id = "wam/base_link"
    b.grid.x_step = b.grid.y_step = b.grid.theta_step = 1.0
    b.grid.x_count = b.grid.y_count = b.grid.theta_count = 1
    b.cell_indices = [0]
    b.probabilities = [1.0]
    return b


@pytest.fixture
def graph(dds_domain, tmp_path):
    g = Graph(dds_domain, tmp_path / "bag")
    yield g
    g.close()


def test_every_node_reports_its_status_and_counts_refusals(graph):
    g = graph
    g.spin_until(lambda: all(g.reports.values()), lambda: "a report of every node: "
                 + ", ".join(n for n, r in g.reports.items() if not r))
    # The estimator's status holds its prior once sim_arm's estimate is in; wait for it there...
    g.spin_until(lambda: values(g.latest("belief_estimator"))["belief"].endswith("nats"),
                 "the estimator's belief in its report")
    # ... and the selector's, once that belief reached it.
    g.spin_until(lambda: values(g.latest("wrt_selector"))["episode state"] == "idle",
                 "the selector's report with a belief")
    for node, name in NAMES.items():
        s = g.latest(node)
        assert s.name == name
        assert s.hardware_id == HARDWARE[node], s
        assert s.level == DiagnosticStatus.OK, (node, s.message, values(s))
        v = values(s)
        missing = [k for k in KEYS[node] if k not in v]
        assert not missing, (node, missing, v)
        assert v["messages refused"] == "0", (node, v)
    arm = values(g.latest("sim_arm"))
    assert (arm["motion"], arm["pending commands"], arm["object"]) == ("idle", "0", "pitcher")
    assert arm["object knocked by command"] == "none"
    est = values(g.latest("belief_estimator"))
    assert est["tables loaded"].startswith("none: the probe model"), est
    sel = values(g.latest("wrt_selector"))
    assert (sel["episode state"], sel["last episode"]) == ("idle", "none yet"), sel
    bag = g.latest("bag_recorder")
    # The recorder records the nodes' topics, /diagnostics among them.
    g.spin_until(lambda: int(values(g.latest("bag_recorder"))["messages recorded"]) > 0,
                 "messages in the bag")
    assert g.latest("bag_recorder").message.startswith("recording "), bag.message

    # A refused message: counted on its topic, WARN in the next report, OK in the one after.
    g.spin_until(lambda: g.command_pub.get_subscription_count() >= 2,
                 "sim_arm's and the estimator's command subscriptions")
    g.spin_until(lambda: g.belief_pub.get_subscription_count() >= 1,
                 "the selector's belief subscription")
    g.command_pub.publish(bad_command())
    g.belief_pub.publish(off_grid_belief())
    refusals = {
        "sim_arm": "refused on /wrt/trajectory_command",
        "belief_estimator": "refused on /wrt/trajectory_command",
        "wrt_selector": "refused on /wrt/belief",
    }
    def first_counting(node, key):
        """The index of `node`'s first report counting the refusal, or None."""
        return next((i for i, (_, r) in enumerate(g.reports[node]) if values(r)[key] == "1"),
                    None)

    # Each refusing node's first report that counts it, and the one after that.
    g.spin_until(
        lambda: all((i := first_counting(n, k)) is not None and len(g.reports[n]) > i + 1
                    for n, k in refusals.items()),
        "two reports of each refusing node after the refusal",
    )
    for node, key in refusals.items():
        i = first_counting(node, key)
        s, after = g.reports[node][i][1], g.reports[node][i + 1][1]
        assert s.level == DiagnosticStatus.WARN, (node, s.message)
        assert "1 message(s) refused since the last report" in s.message, s.message
        assert values(s)["messages refused"] == "1"
        assert after.level == DiagnosticStatus.OK, (node, after.message)
        assert values(after)[key] == "1", "the count stays"
    assert values(g.latest("sim_arm"))["motion"] == "idle", "the refused command did not run"
    assert values(g.latest("belief_estimator"))["pending commands"] == "0"

    # About 1 Hz: over a window of W s, each node sends W - 1 to W + 1 reports (its timer ticks
    # every PERIOD s; the window's two ends cut at most one tick each).
    window = 6.0
    start = time.monotonic()
    g.spin_until(lambda: time.monotonic() - start >= window, "the end of the window",
                 timeout=window + 5)
    end = time.monotonic()
    for node in NAMES:
        n = sum(1 for at, _ in g.reports[node] if start <= at < end)
        low, high = round(window / PERIOD) - 1, round(window / PERIOD) + 1
        assert low <= n <= high, f"{node}: {n} reports in {end - start:.2f} s"

    for node in NAMES:
        code, _, err = g.stop(node)
        assert code == 0, f"{node}: {err}"
