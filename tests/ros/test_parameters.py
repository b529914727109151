"""What ROS tools see of the four nodes' parameters, and the topic types of their graph.

docs/parameters.md's table (rendered from the nodes' parameter tables, nodes/src/parameters.rs,
and checked against them by a unit test) gives every parameter of every node with the descriptor
the node declares it with. With sim_arm, belief_estimator, wrt_selector and bag_recorder up, this
test asks each node over DDS from rclpy, as `ros2 param describe` and rqt_reconfigure do:
`list_parameters` lists exactly the table's parameters; `describe_parameters` answers each row's
type, description, range (integer_range / floating_point_range with from, to and step),
read-only flag and additional constraints; `get_parameter_types` agrees; an unknown name gets an
empty answer, as from rclcpp and rclpy nodes; a set outside a range is refused with a reason
naming the range, and a set of a read-only parameter as read-only.

The graph test lists the topics and types rclpy sees with the four nodes up: one type per topic,
the one ROS uses for it (docs/qos.md's, which has `/clock` as rosgraph_msgs/msg/Clock), and no
topic or type of any other kind (ros2-client subscribed to `/clock` as
builtin_interfaces/msg/Time before patches/ros2-client).
"""

import contextlib
import os

import pytest
from conftest import ROOT, NodeProcess
from peer import Peer as PeerBase
from peer import exe
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import (
    DescribeParameters,
    GetParameters,
    GetParameterTypes,
    ListParameters,
    SetParameters,
)
from test_qos import read_table as qos_table

DEADLINE = 30.0
TABLE_HEADER = (
    "| node | name | type | default | from | to | step | read_only "
    "| additional_constraints | description |"
)
EVERY_NODE = "every node"
NODES = ["sim_arm", "belief_estimator", "wrt_selector", "bag_recorder"]


def cells(line):
    """The cells of a table line; `\\|` is a `|` inside a cell."""
    marker = "\0"
    parts = line.strip().strip("|").replace("\\|", marker).split("|")
    return [p.strip().replace(marker, "|") for p in parts]


def read_table():
    """The rows of docs/parameters.md's table as dicts keyed by the header's cells."""
    lines = (ROOT / "docs/parameters.md").read_text().splitlines()
    start = lines.index(TABLE_HEADER)
    keys = cells(TABLE_HEADER)
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        row = cells(line)
        assert len(row) == len(keys), line
        row = dict(zip(keys, row))
        row["name"] = row["name"].strip("`")
        rows.append(row)
    return rows


def node_rows(node):
    """The node's rows and the every-node rows."""
    rows = [r for r in read_table() if r["node"] in (node, EVERY_NODE)]
    assert any(r["node"] == node for r in rows), f"no rows for {node} in docs/parameters.md"
    return rows


def ros_type(row):
    return getattr(ParameterType, "PARAMETER_" + row["type"].upper())


def commands(tmp_path):
    """(node, command, the log line that says it is up) of each of the four nodes."""
    params = lambda node: ["--ros-args", "--params-file", f"config/{node}.yaml"]  # noqa: E731
    return [
        ("sim_arm", exe("WRT_SIM_ARM", "sim_arm") + params("sim_arm"), " up: "),
        (
            "belief_estimator",
            exe("WRT_BELIEF_ESTIMATOR", "belief_estimator") + params("belief_estimator"),
            " up: ",
        ),
        ("wrt_selector", exe("WRT_SELECTOR", "wrt_selector") + params("wrt_selector"), " up: "),
        (
            "bag_recorder",
            exe("WRT_BAG_RECORDER", "bag_recorder") + ["--output", str(tmp_path / "bag")],
            "writing ",
        ),
    ]


class Peer(PeerBase):
    """The rclpy participant, created once the four nodes (conftest.NodeProcess) are up."""

    deadline = DEADLINE

    def __init__(self, domain, procs):
        super().__init__(domain, "wrt_param_peer", rosout=False)
        self.nodes = procs

    def check_alive(self, names=None):
        for name, p in self.nodes.items():
            if p.proc.poll() is not None:
                pytest.fail(f"{name} exited ({p.proc.returncode}):\n{p.log()}")

    def failure_context(self):
        return "; ".join(f"{n} log:\n{p.log(10)}" for n, p in self.nodes.items())

    def call(self, srv_type, name, request):
        return super().call(srv_type, name, request, attempt=3.0)


@contextlib.contextmanager
def four_nodes(domain, tmp_path):
    """The four nodes up (each waited for in turn), then the rclpy peer; all stopped after, each
    of them cleanly (exit status 0)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    procs = {}
    peer = None
    try:
        for node, cmd, ready in commands(tmp_path):
            procs[node] = NodeProcess(cmd, env)
            procs[node].wait_ready(ready, DEADLINE)
        peer = Peer(domain, procs)
        yield peer
    finally:
        if peer is not None:
            peer.close()
        codes = {node: p.stop() for node, p in procs.items()}
    for node, code in codes.items():
        assert code == 0, f"{node} exited with {code}:\n{procs[node].log()}"


def outside(row):
    """A value just outside the row's range, as a ParameterValue."""
    if row["type"] == "integer":
        lo, hi = int(row["from"]), int(row["to"])
        v = hi + 1 if hi < 2**63 - 1 else lo - 1
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(row["to"]) + 1)


def check_descriptor(node, row, d):
    what = f"{node}'s {row['name']}"
    assert d.name == row["name"], what
    assert d.type == ros_type(row), what
    assert d.description == row["description"], what
    assert d.additional_constraints == row["additional_constraints"], what
    assert d.read_only == (row["read_only"] == "yes"), what
    assert not d.dynamic_typing, what
    ranged = row["from"] != ""
    if row["type"] == "integer" and ranged:
        assert not d.floating_point_range, what
        assert [(r.from_value, r.to_value, r.step) for r in d.integer_range] == [
            (int(row["from"]), int(row["to"]), int(row["step"]))
        ], what
    elif row["type"] == "double" and ranged:
        assert not d.integer_range, what
        assert [(r.from_value, r.to_value, r.step) for r in d.floating_point_range] == [
            (float(row["from"]), float(row["to"]), float(row["step"]))
        ], what
    else:
        assert not ranged, f"{what}: a range on a {row['type']}"
        assert not d.integer_range and not d.floating_point_range, what


def check_node_parameters(peer, node):
    rows = node_rows(node)
    names = [r["name"] for r in rows]
    srv = lambda s: f"/{node}/{s}"  # noqa: E731

    listed = peer.call(ListParameters, srv("list_parameters"), ListParameters.Request())
    assert sorted(listed.result.names) == sorted(names), node

    described = peer.call(
        DescribeParameters, srv("describe_parameters"), DescribeParameters.Request(names=names)
    ).descriptors
    assert len(described) == len(rows), node
    for row, d in zip(rows, described):
        check_descriptor(node, row, d)

    types = peer.call(
        GetParameterTypes, srv("get_parameter_types"), GetParameterTypes.Request(names=names)
    ).types
    assert list(types) == [ros_type(r) for r in rows], node

    # An undeclared name: no answer at all, as rclcpp's and rclpy's parameter services give.
    unknown = names[:1] + ["no_such_parameter"]
    got = peer.call(
        DescribeParameters, srv("describe_parameters"), DescribeParameters.Request(names=unknown)
    )
    assert list(got.descriptors) == [], node
    got = peer.call(
        GetParameterTypes, srv("get_parameter_types"), GetParameterTypes.Request(names=unknown)
    )
    assert list(got.types) == [], node

    # Outside each range: refused, naming the range (read-only ones: refused as read-only),
    # and the value stays.
    ranged = [r for r in rows if r["from"] != ""]
    if not ranged:
        return
    ranged_names = [r["name"] for r in ranged]

    def values():
        return peer.call(
            GetParameters, srv("get_parameters"), GetParameters.Request(names=ranged_names)
        ).values

    before = values()
    sets = [Parameter(name=r["name"], value=outside(r)) for r in ranged]
    results = peer.call(
        SetParameters, srv("set_parameters"), SetParameters.Request(parameters=sets)
    ).results
    assert len(results) == len(ranged), node
    for row, res in zip(ranged, results):
        what = f"{node}'s {row['name']}"
        assert not res.successful, what
        if row["read_only"] == "yes":
            assert "read-only" in res.reason, (what, res.reason)
        else:
            assert f"[{row['from']}, {row['to']}]" in res.reason, (what, res.reason)
            assert row["name"] in res.reason, (what, res.reason)
    assert values() == before, node


def test_every_parameter_is_described(dds_domain, tmp_path):
    with four_nodes(dds_domain, tmp_path) as peer:
        for node in NODES:
            check_node_parameters(peer, node)


def expected_types():
    """{topic: type} of every topic the four nodes (and ros2-client on each, `/clock` among
    them) use, from docs/qos.md."""
    want = {}
    for r in qos_table():
        if r["kind"] in ("server", "client") or r["reliability"] == "as offered":
            continue
        if r["kind"] == "action server":
            # An action's two topics, under the node's name (rcl_action's layout).
            name = r["name"].replace("~", f"/{r['node']}", 1)
            pkg, _, action = r["type"].split("/")
            want[f"{name}/_action/feedback"] = f"{pkg}/action/{action}_FeedbackMessage"
            want[f"{name}/_action/status"] = "action_msgs/msg/GoalStatusArray"
            continue
        assert r["name"].startswith("/"), r
        assert want.setdefault(r["name"], r["type"]) == r["type"], r
    assert want["/clock"] == "rosgraph_msgs/msg/Clock", want
    return want


def test_the_graph_has_one_ros_type_per_topic(dds_domain, tmp_path):
    want = expected_types()
    with four_nodes(dds_domain, tmp_path) as peer:

        def listed():
            return dict(peer.node.get_topic_names_and_types())

        # Every topic of the four nodes is discovered, and `/clock` (ros2-client's time source
        # reader on each node) too.
        peer.spin_until(
            lambda: set(want) <= set(listed()),
            lambda: f"the topics {sorted(set(want) - set(listed()))}",
        )
        for node in NODES:
            peer.spin_until(
                lambda n=node: (n, "/") in peer.node.get_node_names_and_namespaces(),
                f"node {node} in the graph",
            )
        graph = listed()
        foreign = {t: types for t, types in graph.items() if t not in want}
        assert not foreign, f"topics no node of the set has: {foreign}"
        for topic, types in graph.items():
            assert types == [want[topic]], f"{topic}: {types}, ROS uses {want[topic]}"
