"""Every topic and service of every node against the rclpy profiles a user reaches for.

docs/qos.md's table (rendered from the nodes' endpoint tables, nodes/src/endpoints.rs, and
checked against them by a unit test) says, for each endpoint, its reliability and durability and,
for rclpy's default profile, `qos_profile_sensor_data` and transient local (depth 1), whether a
user's counterpart matches (`yes`) or is refused (`no: POLICY, ...`). This test reads that table
and, per node (one DDS test each), starts the node, then an rclpy participant (after the node is
up: the order that avoids the discovery race of issue 12), creates for each row and profile the
counterpart (a subscription to a publisher, a publisher to a subscription, a client of a server),
and asserts what the row promises: matched (a matched publisher or subscription, a ready
service) and no incompatible-QoS event, or rclpy's incompatible-QoS event naming one of the
policies and nothing matched. It also checks the reliability and durability the node's endpoints
advertise in the ROS graph, and that samples flow where the node publishes on its own (the joint
states, the tool pose, the latched estimate to a transient-local reader).
"""

import os

import pytest
from conftest import ROOT, NodeProcess, message_class
from peer import Peer as PeerBase
from peer import exe
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.qos import (
    DurabilityPolicy,
    QoSPolicyKind,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

DEADLINE = 20.0
PEER = "wrt_qos_peer"
TABLE_HEADER = (
    "| node | name | kind | type | reliability | durability | history "
    "| default | sensor_data | transient_local |"
)
EVERY_NODE = "every node"
# The rclpy profiles of the table's last three columns (nodes/src/ros/qos.rs USER_PROFILES).
PROFILES = {
    "default": QoSProfile(depth=10),
    "sensor_data": qos_profile_sensor_data,
    "transient_local": QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL),
}
RELIABILITY = {"reliable": ReliabilityPolicy.RELIABLE, "best effort": ReliabilityPolicy.BEST_EFFORT}
DURABILITY = {
    "volatile": DurabilityPolicy.VOLATILE,
    "transient local": DurabilityPolicy.TRANSIENT_LOCAL,
}
# Topics the node publishes on its own, and the profiles whose readers must get a sample: the
# streams at their rate, the latched estimate to a transient-local reader only (it was published
# before the reader joined).
FLOWS = {
    "sim_arm": {
        "/wam/joint_states": ("default", "sensor_data"),
        "/bhand/joint_states": ("default", "sensor_data"),
        "/wam/pose": ("default", "sensor_data"),
        "/wrt/initial_estimate": ("transient_local",),
    },
}
# What the recorder records in its test: one topic per profile, published with that profile.
RECORDER_TYPE = "std_msgs/msg/String"


def read_table():
    """The rows of docs/qos.md's endpoint table as dicts keyed by the header's cells."""
    lines = (ROOT / "docs/qos.md").read_text().splitlines()
    start = lines.index(TABLE_HEADER)
    keys = [c.strip() for c in TABLE_HEADER.strip("|").split("|")]
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
        assert len(cells) == len(keys), line
        rows.append(dict(zip(keys, cells)))
    return rows


def node_rows(node):
    """The node's rows and the every-node rows, `~` resolved under the node's name."""
    rows = []
    for r in read_table():
        if r["node"] in (node, EVERY_NODE):
            rows.append(dict(r, name=r["name"].replace("~", f"/{node}", 1)))
    assert rows, f"no rows for {node} in docs/qos.md"
    return rows


def expect(cell):
    """(True, None) for `yes`, (False, {policies}) for `no: A, B`, None for `-`."""
    if cell == "-":
        return None
    if cell == "yes":
        return True, None
    assert cell.startswith("no: "), cell
    return False, {p.strip() for p in cell[len("no: ") :].split(",")}


class Probe:
    """One rclpy counterpart of one row under one profile, and what it saw."""

    def __init__(self, row, profile):
        self.row, self.profile = row, profile
        self.incompatible = []
        self.samples = 0
        self.entity = None

    def on_incompatible(self, info):
        self.incompatible.append(QoSPolicyKind(info.last_policy_kind).name)

    def on_sample(self, _msg):
        self.samples += 1

    def matched(self):
        kind = self.row["kind"]
        if kind == "publisher":
            return self.entity.get_publisher_count() > 0
        if kind == "subscription":
            return self.entity.get_subscription_count() > 0
        return self.entity.service_is_ready()

    def what(self):
        return f"{self.row['kind']} {self.row['name']} with {self.profile}"


class Peer(PeerBase):
    """The rclpy participant, created after the node (a conftest.NodeProcess) is up."""

    deadline = DEADLINE

    def __init__(self, domain, node):
        # No /rosout writer or reader of our own, and no /parameter_events writer below: a
        # reader of those topics must match the Rust node's writer, not this participant's.
        super().__init__(
            domain, PEER, rosout=False, enable_rosout=False, start_parameter_services=False
        )
        if self.node._parameter_event_publisher is not None:
            self.node.destroy_publisher(self.node._parameter_event_publisher)
            self.node._parameter_event_publisher = None
        self.proc = node

    def check_alive(self, names=None):
        if self.proc.proc.poll() is not None:
            pytest.fail(f"the node exited ({self.proc.proc.returncode}):\n{self.proc.log()}")

    def failure_context(self):
        return f"node log:\n{self.proc.log()}"

    def probe(self, row, profile_name):
        p = Probe(row, profile_name)
        qos = PROFILES[profile_name]
        n = self.node
        if row["kind"] == "publisher":
            cls = message_class(row["type"])
            p.entity = n.create_subscription(
                cls,
                row["name"],
                p.on_sample,
                qos,
                event_callbacks=SubscriptionEventCallbacks(incompatible_qos=p.on_incompatible),
            )
        elif row["kind"] == "subscription":
            cls = message_class(row["type"])
            p.entity = n.create_publisher(
                cls,
                row["name"],
                qos,
                event_callbacks=PublisherEventCallbacks(incompatible_qos=p.on_incompatible),
            )
        else:
            assert profile_name == "default", row
            pkg, _, name = row["type"].split("/")
            srv = getattr(__import__(f"{pkg}.srv", fromlist=[name]), name)
            # rclpy's clients use qos_profile_services_default, the table's "default" column.
            p.entity = n.create_client(srv, row["name"])
        return p



def advertised(peer, row):
    """The QoS profiles the ROS graph shows for the Rust node's endpoints of `row`: every one on
    the topic but this participant's (the domain holds only the two; the recorder's raw readers
    are not listed under its node name, so the name cannot select them)."""
    n = peer.node
    if row["kind"] == "publisher":
        found = n.get_publishers_info_by_topic(row["name"])
    else:
        found = n.get_subscriptions_info_by_topic(row["name"])
    return [i.qos_profile for i in found if i.node_name != PEER]


def check_node(domain, node, cmd, ready, rows, flows=None, advertised_as=None):
    """Starts `cmd`, waits for `ready` in its log, then checks every row of `rows` under every
    profile the row has an outcome for (see the module doc)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    proc = NodeProcess(cmd, env)
    peer = None
    try:
        proc.wait_ready(ready, DEADLINE)
        peer = Peer(domain, proc)
        probes = []
        for row in rows:
            for profile in PROFILES:
                outcome = expect(row[profile])
                if outcome is not None:
                    probes.append((peer.probe(row, profile), outcome))

        def settled(p, outcome):
            match, _ = outcome
            return p.matched() if match else bool(p.incompatible)

        def unsettled():
            left = [p.what() for p, o in probes if not settled(p, o)]
            return f"{len(left)} of {len(probes)} outcomes: " + "; ".join(left)

        peer.spin_until(lambda: all(settled(p, o) for p, o in probes), unsettled)

        for p, (match, policies) in probes:
            if match:
                assert not p.incompatible, f"{p.what()}: matched, yet incompatible {p.incompatible}"
            else:
                assert not p.matched(), f"{p.what()}: refused on {p.incompatible}, yet matched"
                assert set(p.incompatible) <= policies, (
                    f"{p.what()}: refused on {p.incompatible}, the table says {policies}"
                )

        # What the node's endpoints advertise, as the table says (services' and actions' hidden
        # topics aside: tests/ros/test_action.py checks the action with rclpy's ActionClient).
        for row in rows:
            if row["kind"] not in ("publisher", "subscription"):
                continue
            want = advertised_as(row) if advertised_as else row
            if want is None:
                continue
            peer.spin_until(
                lambda r=row: advertised(peer, r),
                lambda r=row: f"{node}'s {r['kind']} {r['name']} in the graph",
            )
            for q in advertised(peer, row):
                assert q.reliability == RELIABILITY[want["reliability"]], (row, q)
                assert q.durability == DURABILITY[want["durability"]], (row, q)

        flow = [
            p
            for p, _ in probes
            if p.profile in (flows or {}).get(p.row["name"], ()) and p.row["kind"] == "publisher"
        ]
        assert len(flow) == sum(len(v) for v in (flows or {}).values()), "a flow names no row"
        peer.spin_until(
            lambda: all(p.samples > 0 for p in flow),
            lambda: "samples on " + ", ".join(p.what() for p in flow if not p.samples),
        )
    finally:
        if peer is not None:
            peer.close()
        code = proc.stop()
    assert code == 0, f"{node} exited with {code}:\n{proc.log()}"


def test_sim_arm_qos(dds_domain):
    check_node(
        dds_domain,
        "sim_arm",
        exe("WRT_SIM_ARM", "sim_arm") + ["--ros-args", "--params-file", "config/sim_arm.yaml"],
        " up: ",
        node_rows("sim_arm"),
        flows=FLOWS["sim_arm"],
    )


def test_belief_estimator_qos(dds_domain):
    check_node(
        dds_domain,
        "belief_estimator",
        exe("WRT_BELIEF_ESTIMATOR", "belief_estimator")
        + ["--ros-args", "--params-file", "config/belief_estimator.yaml"],
        " up: ",
        node_rows("belief_estimator"),
    )


def test_wrt_selector_qos(dds_domain):
    check_node(
        dds_domain,
        "wrt_selector",
        exe("WRT_SELECTOR", "wrt_selector")
        + ["--ros-args", "--params-file", "config/wrt_selector.yaml"],
        " up: ",
        node_rows("wrt_selector"),
    )


def test_bag_recorder_qos(dds_domain, tmp_path):
    """The recorder's one row (`each recorded topic`) becomes one topic per profile, each
    published by rclpy with that profile; the recorder's reader must match each, advertising the
    reliability and durability that profile offers."""
    rows = []
    generic = None
    for r in node_rows("bag_recorder"):
        if r["name"] == "each recorded topic":
            generic = r
        else:
            rows.append(r)
    assert generic is not None and generic["reliability"] == "as offered", generic
    offered = {}
    for profile in PROFILES:
        topic = f"/qos_test/{profile}"
        cells = {k: "-" for k in PROFILES}
        cells[profile] = generic[profile]
        rows.append(dict(generic, name=topic, type=RECORDER_TYPE, **cells))
        q = PROFILES[profile]
        offered[topic] = {
            "reliability": next(k for k, v in RELIABILITY.items() if v == q.reliability),
            "durability": next(k for k, v in DURABILITY.items() if v == q.durability),
        }
    topics = ",".join(offered)
    check_node(
        dds_domain,
        "bag_recorder",
        exe("WRT_BAG_RECORDER", "bag_recorder")
        + ["--output", str(tmp_path / "bag"), "--topics", topics],
        "writing ",
        rows,
        advertised_as=lambda r: offered.get(r["name"], r),
    )


def test_the_table_parses_and_covers_every_node():
    """No DDS: the rclpy test's reading of docs/qos.md sees each node and every outcome cell."""
    rows = read_table()
    nodes = {r["node"] for r in rows}
    assert nodes == {"sim_arm", "belief_estimator", "wrt_selector", "bag_recorder", EVERY_NODE}
    for r in rows:
        for profile in PROFILES:
            expect(r[profile])
        if r["kind"] in ("publisher", "subscription") and r["reliability"] != "as offered":
            message_class(r["type"])
