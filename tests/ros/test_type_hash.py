"""The RIHS01 type hashes of the Rust types (wrt_msgs TYPE_HASH) equal the reference ones.

Two references, both independent of the Rust code: rosidl's own, i.e. the `type_hashes` of the
`.json` type descriptions rosidl_generator_type_description installs beside every interface of
the Kilted wheels (and of wrt_msgs, built into the venv by prepare-python-peer), and rosbags'
`hash_rihs01` (its Kilted type store for the standard types, the `.msg` texts for wrt_msgs).
These need no DDS; the last test checks, over DDS, the hashes every endpoint of the Rust nodes
advertises: their topics, services and action, and ros2-client's own endpoints.
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, NodeProcess, cdr_dump_cmd
from peer import Peer, exe
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from test_qos import node_rows

MSGS = ROOT / "msgs"


@pytest.fixture(scope="session")
def rust():
    """{type_name: hash} as the Rust side computes them (`cdr_dump hashes`)."""
    out = subprocess.run(
        cdr_dump_cmd() + ["hashes"], cwd=ROOT, check=True, capture_output=True, text=True
    )
    return dict(line.split("\t") for line in out.stdout.splitlines())


# The types rosidl derives from an action, besides its goal, result and feedback.
ACTION_DERIVED = (
    "SendGoal_Request",
    "SendGoal_Response",
    "GetResult_Request",
    "GetResult_Response",
    "FeedbackMessage",
)


def rosidl_hash(type_name):
    """The hash rosidl computed for `pkg/msg/Type`, `pkg/srv/Type_Request`, `pkg/srv/Type`,
    `pkg/action/Type_Goal` or `pkg/action/Type_SendGoal_Request` (an action's parts and derived
    types are in the action's own description)."""
    pkg, kind, name = type_name.split("/")
    action_parts = "|".join(ACTION_DERIVED + ("Goal", "Result", "Feedback"))
    part = {"srv": r"_(Request|Response)$", "action": rf"_({action_parts})$"}.get(kind)
    base = re.sub(part, "", name) if part else name
    path = Path(sys.prefix) / "share" / pkg / kind / f"{base}.json"
    hashes = json.loads(path.read_text())["type_hashes"]
    return {h["type_name"]: h["hash_string"] for h in hashes}[type_name]


def interface_texts():
    """{type_name: .msg text} of every message, service half and action part the Rust crate is
    built from, and the service type names."""
    texts, services = {}, []
    for f in sorted((MSGS / "action").glob("*.action")):
        goal, result, feedback = re.split(r"^---\s*$", f.read_text(), flags=re.M)
        for part, text in (("Goal", goal), ("Result", result), ("Feedback", feedback)):
            texts[f"wrt_msgs/action/{f.stem}_{part}"] = text
    sources = [("wrt_msgs", MSGS / "msg")] + [
        (p.name, p / kind) for p in sorted((MSGS / "std").iterdir()) for kind in ("msg", "srv")
    ]
    for pkg, folder in sources:
        for f in sorted(folder.glob("*.msg")):
            texts[f"{pkg}/msg/{f.stem}"] = f.read_text()
        for f in sorted(folder.glob("*.srv")):
            services.append(f"{pkg}/srv/{f.stem}")
            request, response = re.split(r"^---\s*$", f.read_text(), flags=re.M)
            texts[f"{pkg}/srv/{f.stem}_Request"] = request
            texts[f"{pkg}/srv/{f.stem}_Response"] = response
    return texts, services


TEXTS, SERVICES = interface_texts()
DERIVED = [
    f"wrt_msgs/action/{f.stem}_{d}"
    for f in sorted((MSGS / "action").glob("*.action"))
    for d in ACTION_DERIVED
]


def uses_char(type_name, store):
    """Whether the type or a type it nests has a `char` field (directly or as array element)."""
    seen, todo = set(), [type_name]
    while todo:
        t = todo.pop()
        if t in seen:
            continue
        seen.add(t)
        for _, desc in store.fielddefs[t][1]:
            node = desc[1][0] if desc[0] in (Nodetype.ARRAY, Nodetype.SEQUENCE) else desc
            if node[0] == Nodetype.NAME:
                todo.append(node[1])
            elif node[1][0] == "char":
                return True
    return False


def rosbags_store():
    """rosbags' Kilted store plus wrt_msgs and the service halves, registered from their text."""
    store = get_typestore(Stores.ROS2_KILTED)
    store.register({t: parse(text, t) for t, text in TEXTS.items() if t not in store.fielddefs})
    return store


def parse(text, type_name):
    """rosbags' definition of `text` as `type_name` (it would file a service half under
    `pkg/srv/msg/Name`, so the name is given back)."""
    (fields,) = get_types_from_msg(text, type_name).values()
    return fields


def test_every_type_and_service_has_a_hash(rust):
    assert set(rust) == set(TEXTS) | set(SERVICES) | set(DERIVED)
    assert "std_srvs/srv/Trigger" in SERVICES
    for t, h in rust.items():
        assert re.fullmatch(r"RIHS01_[0-9a-f]{64}", h), (t, h)


@pytest.mark.parametrize("type_name", sorted(TEXTS) + SERVICES + DERIVED)
def test_hash_equals_rosidls(rust, type_name):
    assert rust[type_name] == rosidl_hash(type_name)


@pytest.mark.parametrize("type_name", sorted(TEXTS))
def test_hash_equals_rosbags(rust, type_name):
    store = rosbags_store()
    if uses_char(type_name, store):
        # rosbags describes a `char` field as FIELD_TYPE_CHAR (13); rosidl turns a .msg `char`
        # into an IDL uint8 first and describes it as FIELD_TYPE_UINT8 (3). rosidl is the
        # reference (checked above); rosbags agrees once its `char` is read as uint8.
        assert store.hash_rihs01(type_name) != rust[type_name]
        fixed = get_typestore(Stores.EMPTY)
        fixed.register({
            t: parse(re.sub(r"^char\b", "uint8", text, flags=re.M), t) for t, text in TEXTS.items()
        })
        assert fixed.hash_rihs01(type_name) == rust[type_name]
        return
    assert store.hash_rihs01(type_name) == rust[type_name]


def test_the_char_exception_is_service_event_info_alone():
    store = rosbags_store()
    assert [t for t in TEXTS if uses_char(t, store)] == ["service_msgs/msg/ServiceEventInfo"]


def dds_endpoints(row):
    """The DDS endpoints of a row of docs/qos.md: (`publisher` or `subscription`, DDS topic,
    ROS type), as rmw maps topics, services and actions onto DDS."""
    name, ty, kind = row["name"], row["type"], row["kind"]
    pub, sub = "publisher", "subscription"
    if kind in (pub, sub):
        return [(kind, f"rt{name}", ty)]
    if kind in ("server", "client"):
        requester, replier = (sub, pub) if kind == "server" else (pub, sub)
        return [
            (requester, f"rq{name}Request", f"{ty}_Request"),
            (replier, f"rr{name}Reply", f"{ty}_Response"),
        ]
    assert kind == "action server", row
    out = []
    for service, service_type in (
        ("send_goal", f"{ty}_SendGoal"),
        ("get_result", f"{ty}_GetResult"),
        ("cancel_goal", "action_msgs/srv/CancelGoal"),
    ):
        out += dds_endpoints(
            {"name": f"{name}/_action/{service}", "type": service_type, "kind": "server"}
        )
    return out + [
        (pub, f"rt{name}/_action/feedback", f"{ty}_FeedbackMessage"),
        (pub, f"rt{name}/_action/status", "action_msgs/msg/GoalStatusArray"),
    ]


def ros_type(dds_type):
    """`pkg/kind/Name` of a DDS type name `pkg::kind::dds_::Name_`."""
    pkg, kind, dds, name = dds_type.split("::")
    assert dds == "dds_" and name.endswith("_"), dds_type
    return f"{pkg}/{kind}/{name[:-1]}"


NODES = {
    "sim_arm": ("WRT_SIM_ARM", "config/sim_arm.yaml"),
    "belief_estimator": ("WRT_BELIEF_ESTIMATOR", "config/belief_estimator.yaml"),
    "wrt_selector": ("WRT_SELECTOR", "config/wrt_selector.yaml"),
}


def test_every_endpoint_advertises_its_type_hash(dds_domain):
    """Every DDS endpoint of three Rust nodes (each row of docs/qos.md: topics, the services'
    request and reply topics, the action's five, and ros2-client's own: `/rosout`, the parameter
    services and events, `/clock`), shows rclpy, through the `typehash=` USER_DATA of its
    discovery data, the hash rosidl gives its type, as rmw's endpoints do: the request and reply
    topics of a service the hashes of its `_Request` and `_Response`, an action's those of its
    derived types. Then the whole graph, `ros_discovery_info` and rclpy's own endpoints too: no
    endpoint shows `INVALID` or a hash that is not its type's."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(dds_domain))
    procs, peer = {}, None
    try:
        for node, (var, params) in NODES.items():
            procs[node] = NodeProcess(
                exe(var, node) + ["--ros-args", "--params-file", params], env
            )
        for proc in procs.values():
            proc.wait_ready(" up: ", 20.0)
        peer = Peer(dds_domain, "type_hash_peer", rosout=False)
        want = {
            (node, kind, topic, ty)
            for node in NODES
            for row in node_rows(node)
            for kind, topic, ty in dds_endpoints(row)
        }
        assert {k for _, k, _, _ in want} == {"publisher", "subscription"}
        assert any("/_action/" in t for _, _, t, _ in want), "no action in the table"

        def info(kind, topic):
            f = (
                peer.node.get_publishers_info_by_topic
                if kind == "publisher"
                else peer.node.get_subscriptions_info_by_topic
            )
            return f(topic, no_mangle=True)

        def seen(node, kind, topic):
            return [i for i in info(kind, topic) if i.node_name == node]

        def missing():
            return sorted(w[:3] for w in want if not seen(*w[:3]))

        peer.spin_until(lambda: not missing(), lambda: f"endpoints not seen: {missing()}")
        for node, kind, topic, ty in sorted(want):
            (i,) = seen(node, kind, topic)
            assert ros_type(i.topic_type) == ty, (node, topic, i.topic_type)
            assert str(i.topic_type_hash) == rosidl_hash(ty), (node, kind, topic)

        everything = peer.node.get_topic_names_and_types(no_demangle=True)
        assert "ros_discovery_info" in {t for t, _ in everything}
        for topic, _ in everything:
            for kind in ("publisher", "subscription"):
                for i in info(kind, topic):
                    want_hash = rosidl_hash(ros_type(i.topic_type))
                    assert str(i.topic_type_hash) == want_hash, (i.node_name, kind, topic)
    finally:
        if peer is not None:
            peer.close()
        codes = {n: p.stop() for n, p in procs.items()}
    assert all(c == 0 for c in codes.values()), {n: procs[n].log() for n in procs}
