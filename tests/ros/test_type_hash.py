"""The RIHS01 type hashes of the Rust types (wrt_msgs TYPE_HASH) equal the reference ones.

Two references, both independent of the Rust code: rosidl's own, i.e. the `type_hashes` of the
`.json` type descriptions rosidl_generator_type_description installs beside every interface of
the Kilted wheels (and of wrt_msgs, built into the venv by prepare-python-peer), and rosbags'
`hash_rihs01` (its Kilted type store for the standard types, the `.msg` texts for wrt_msgs).
These need no DDS; the last test checks, over DDS, the hashes a Rust node's endpoints advertise.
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


def rosidl_hash(type_name):
    """The hash rosidl computed for `pkg/msg/Type`, `pkg/srv/Type_Request`, `pkg/srv/Type` or
    `pkg/action/Type_Goal` (an action's parts are in the action's own description)."""
    pkg, kind, name = type_name.split("/")
    part = {"srv": r"_(Request|Response)$", "action": r"_(Goal|Result|Feedback)$"}.get(kind)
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
    assert set(rust) == set(TEXTS) | set(SERVICES)
    assert "std_srvs/srv/Trigger" in SERVICES
    for t, h in rust.items():
        assert re.fullmatch(r"RIHS01_[0-9a-f]{64}", h), (t, h)


@pytest.mark.parametrize("type_name", sorted(TEXTS) + SERVICES)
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


def test_rust_endpoints_advertise_their_type_hash(dds_domain):
    """sim_arm's publishers and subscription (docs/qos.md's rows) show rclpy, through the
    `typehash=` USER_DATA of their discovery data, the hash rclpy's own endpoints of the type
    carry: rosbags' value. (Its services and ros2-client's own endpoints, /rosout and the
    parameter services, do not yet: see docs/nodes.md, Type hashes.)"""
    # The "every node" rows (/rosout) are ros2-client's own endpoints, made without a hash.
    rows = [
        r
        for r in node_rows("sim_arm")
        if r["node"] == "sim_arm" and r["kind"] in ("publisher", "subscription")
    ]
    assert {r["kind"] for r in rows} == {"publisher", "subscription"}, rows
    store = get_typestore(Stores.ROS2_KILTED)
    store.register({t: parse(TEXTS[t], t) for t in TEXTS if t.startswith("wrt_msgs/")})
    env = dict(os.environ, ROS_DOMAIN_ID=str(dds_domain))
    cmd = exe("WRT_SIM_ARM", "sim_arm") + ["--ros-args", "--params-file", "config/sim_arm.yaml"]
    proc = NodeProcess(cmd, env)
    peer = None
    try:
        proc.wait_ready(" up: ", 20.0)
        peer = Peer(dds_domain, "type_hash_peer", rosout=False)

        def seen(row):
            info = (
                peer.node.get_publishers_info_by_topic
                if row["kind"] == "publisher"
                else peer.node.get_subscriptions_info_by_topic
            )(row["name"])
            return {str(i.topic_type_hash) for i in info if i.node_name == "sim_arm"}

        def missing():
            return [r["name"] for r in rows if not seen(r)]

        peer.spin_until(lambda: not missing(), lambda: f"sim_arm's endpoints {missing()}")
        for r in rows:
            assert seen(r) == {store.hash_rihs01(r["type"])}, r
    finally:
        if peer is not None:
            peer.close()
        code = proc.stop()
    assert code == 0, proc.log()
