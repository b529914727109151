"""Shared helpers of the Python ROS 2 peer tests.

Run through tests/ros/run, which prepares the venv, builds the Rust side and runs pytest inside
launch-scripts/isolate (a network namespace with only loopback).
"""

import importlib
import os
import subprocess
from pathlib import Path

import pytest
from rosidl_parser import definition as idl

ROOT = Path(__file__).resolve().parents[2]


def require_isolation():
    """Refuses to go on outside an isolated namespace: no DDS traffic may leave loopback."""
    if not os.environ.get("WRT_NETNS"):
        pytest.fail("not inside launch-scripts/isolate (WRT_NETNS unset): refusing to open DDS")


_domains_used = []


def pytest_collection_finish(session):
    """With WRT_LIST_TESTS=FILE, writes each collected test to FILE as `dds PATH::NAME` (it opens
    DDS participants: it asks for `dds_domain`, directly or through a fixture) or `local
    PATH::NAME`, so that tests/ros/run can give every DDS test a network namespace of its own."""
    out = os.environ.get("WRT_LIST_TESTS")
    if not out:
        return
    with open(out, "w") as f:
        for item in session.items:
            kind = "dds" if "dds_domain" in item.fixturenames else "local"
            f.write(f"{kind} {session.config.rootpath / item.nodeid}\n")


@pytest.fixture
def dds_domain():
    """A ROS domain id of this test alone, so DDS tests cannot see each other's endpoints, nor
    those a finished test leaves for Fast DDS's lease time; tests/ros/run also runs each test
    that asks for it in a network namespace of its own."""
    require_isolation()
    base = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    domain = (base + len(_domains_used) + 1) % 101 + 1
    _domains_used.append(domain)
    return domain


def cdr_dump_cmd():
    exe = os.environ.get("WRT_CDR_DUMP")
    if exe:
        return [exe]
    return ["cargo", "run", "-q", "-p", "wrt_msgs", "--example", "cdr_dump", "--"]


@pytest.fixture(scope="session")
def rust_dump():
    """{(type_name, label): bytes} as the Rust side encodes them."""
    out = subprocess.run(cdr_dump_cmd(), cwd=ROOT, check=True, capture_output=True, text=True)
    dump = {}
    for line in out.stdout.splitlines():
        type_name, label, hexed = line.split("\t")
        dump[(type_name, label)] = bytes.fromhex(hexed)
    return dump


def rust_decode(type_name, data):
    """The bytes the Rust side makes after decoding `data` as `type_name` (canonical CDR)."""
    out = subprocess.run(
        cdr_dump_cmd() + ["decode", type_name, data.hex()],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    )
    return bytes.fromhex(out.stdout.strip())


def message_class(type_name):
    """The rclpy class of `pkg/msg/Type`, `pkg/srv/Type_Request` or `pkg/action/Type_Goal`."""
    pkg, kind, name = type_name.split("/")
    module = importlib.import_module(f"{pkg}.{kind}")
    if kind in ("srv", "action"):
        base, half = name.rsplit("_", 1)
        return getattr(getattr(module, base), half)
    return getattr(module, name)


def fields(msg):
    """(name, rosidl type) of the fields of a message instance or class, in order."""
    return list(zip(msg.get_fields_and_field_types().keys(), msg.SLOT_TYPES))


def nested_class(t):
    return message_class("/".join(t.namespaces + [t.name]))


# The sample rule of wrt_msgs::sample (msgs/src/sample.rs), element for element.
SEQUENCE_LEN = 2
UNSIGNED = {"uint8", "uint16", "uint32", "uint64", "octet", "char"}
SIGNED = {"int8", "int16", "int32", "int64"}


def fill(cls, counter):
    msg = cls()
    for name, t in fields(cls):
        setattr(msg, name, fill_value(t, counter))
    return msg


def fill_value(t, counter):
    if isinstance(t, idl.Array):
        return [fill_value(t.value_type, counter) for _ in range(t.size)]
    if isinstance(t, idl.AbstractSequence):
        n = SEQUENCE_LEN if not isinstance(t, idl.BoundedSequence) else min(2, t.maximum_size)
        return [fill_value(t.value_type, counter) for _ in range(n)]
    if isinstance(t, idl.NamespacedType):
        return fill(nested_class(t), counter)
    counter[0] += 1
    n = counter[0]
    if isinstance(t, idl.AbstractString):
        return f"s{n}"
    name = t.typename
    if name == "boolean":
        return n % 2 == 1
    if name in UNSIGNED:
        return bytes([n % 100]) if name == "octet" else n % 100
    if name in SIGNED:
        return -(n % 100)
    if name == "float":
        return n + 0.25
    if name == "double":
        return n + 0.5
    raise TypeError(f"no sample rule for {name}")


def sample(cls):
    return fill(cls, [0])


# Plain CDR, little-endian, written from the rosidl description: the bytes and which of them are
# alignment padding (Fast DDS leaves padding uninitialised, so only the rest can be compared).
SIZES = {
    "boolean": 1, "octet": 1, "char": 1, "uint8": 1, "int8": 1, "uint16": 2, "int16": 2,
    "uint32": 4, "int32": 4, "uint64": 8, "int64": 8, "float": 4, "double": 8,
}
FORMATS = {
    "boolean": "?", "octet": "c", "char": "B", "uint8": "B", "int8": "b", "uint16": "H",
    "int16": "h", "uint32": "I", "int32": "i", "uint64": "Q", "int64": "q", "float": "f",
    "double": "d",
}


class CdrWriter:
    def __init__(self):
        self.data = bytearray()
        self.pad = []

    def align(self, n):
        while len(self.data) % n:
            self.pad.append(len(self.data))
            self.data.append(0)

    def prim(self, typename, value):
        import struct

        self.align(SIZES[typename])
        self.data += struct.pack("<" + FORMATS[typename], value)

    def string(self, s):
        raw = s.encode()
        self.prim("uint32", len(raw) + 1)
        self.data += raw + b"\0"

    def value(self, t, v):
        if isinstance(t, idl.Array):
            for x in v:
                self.value(t.value_type, x)
        elif isinstance(t, idl.AbstractSequence):
            self.prim("uint32", len(v))
            for x in v:
                self.value(t.value_type, x)
        elif isinstance(t, idl.NamespacedType):
            self.message(v)
        elif isinstance(t, idl.AbstractString):
            self.string(v)
        else:
            self.prim(t.typename, v)

    def message(self, msg):
        fs = fields(msg)
        if not fs:
            # rosidl's placeholder member of an empty structure.
            self.prim("uint8", 0)
        for name, t in fs:
            self.value(t, getattr(msg, name))


def canonical_cdr(msg):
    """(bytes with the CDR_LE header, set of padding offsets in them)."""
    w = CdrWriter()
    w.message(msg)
    return b"\x00\x01\x00\x00" + bytes(w.data), {p + 4 for p in w.pad}


@pytest.fixture(scope="session")
def rust_schemas():
    """{type_name: rosbag2 ros2msg schema text} as the Rust side builds them."""
    out = subprocess.run(
        cdr_dump_cmd() + ["schemas"], cwd=ROOT, check=True, capture_output=True, text=True
    )
    return {
        t: bytes.fromhex(h).decode()
        for t, h in (line.split("\t") for line in out.stdout.splitlines())
    }


def plain(v):
    """A message of any Python implementation (rclpy, rosbags, mcap_ros2) as nested lists/dicts."""
    import dataclasses

    if isinstance(v, (bool, int, float, str)):
        return v
    if isinstance(v, (bytes, bytearray)):
        # rclpy gives each `byte` (octet) as a 1-byte bytes; the bag readers give its integer.
        return v[0] if len(v) == 1 else list(v)
    if hasattr(v, "tolist"):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if hasattr(v, "get_fields_and_field_types"):
        return {k: plain(getattr(v, k)) for k in v.get_fields_and_field_types()}
    if dataclasses.is_dataclass(v):
        # rosbags carries its type name and the constants (UPPER_CASE) as fields too.
        return {
            f.name: plain(getattr(v, f.name))
            for f in dataclasses.fields(v)
            if not f.name.startswith("__") and not f.name.isupper()
        }
    if hasattr(v, "__slots__"):
        return {k: plain(getattr(v, k)) for k in v.__slots__}
    raise TypeError(f"cannot flatten {type(v)}")


class NodeProcess:
    """A Rust node started as a subprocess whose stderr (its console log) is read on a thread,
    so the pipe never fills and the lines are there for assertions and failure messages.

    `wait_ready(marker)` returns once the node has logged a line containing `marker` (its
    endpoints are created by then). Starting the rclpy participant only after that keeps the
    rclpy side from being up before the node, which is the order the discovery race of
    issue 12 needs (an rclpy participant up before the Rust one can miss it)."""

    def __init__(self, cmd, env, cwd=ROOT):
        import threading

        self.cmd = cmd
        self.proc = subprocess.Popen(
            cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
        )
        self.lines = []
        self._cond = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stderr:
            with self._cond:
                self.lines.append(line.rstrip("\n"))
                self._cond.notify_all()
        with self._cond:
            self._cond.notify_all()

    def log(self, last=40):
        with self._cond:
            return "\n".join(self.lines[-last:])

    def wait_ready(self, marker, timeout):
        """Waits until a stderr line contains `marker`; raises RuntimeError naming the command
        and its log when the node exits or `timeout` seconds pass first."""
        import time

        deadline = time.monotonic() + timeout
        with self._cond:
            while not any(marker in line for line in self.lines):
                left = deadline - time.monotonic()
                if self.proc.poll() is not None and not self._reader.is_alive():
                    raise RuntimeError(
                        f"{self.cmd[0]} exited ({self.proc.returncode}) before {marker!r}:\n"
                        + "\n".join(self.lines[-40:])
                    )
                if left <= 0:
                    raise RuntimeError(
                        f"{self.cmd[0]} did not log {marker!r} within {timeout} s:\n"
                        + "\n".join(self.lines[-40:])
                    )
                self._cond.wait(min(left, 0.2))

    def stop(self, timeout=15):
        """SIGINT, then SIGKILL after `timeout` s; returns the exit status."""
        import signal

        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self._reader.join(timeout=5)
        return self.proc.returncode
