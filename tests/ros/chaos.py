#!/usr/bin/env python3
"""Faults, measured: nodes killed and restarted, two hosts over a lossy or slow link, a peer that
dies without cleanup.

    chaos.py [--episodes-per-node 20] [--seed 1] [--smoke] [--json FILE]
             [--only kill|hosts|peer] [--episodes-per-link 10] [--bin-dir DIR] [--keep-logs]

Run it as root from the host's namespace (not inside launch-scripts/isolate): it makes the
network namespaces itself and opens no DDS participant outside them. Every run's whole DDS graph
(the nodes and the rclpy watcher) lives inside the run's own namespace(s), with a domain id of
its own; nothing leaves the machine. The nodes run on the coarse 5 x 5 x 5 grids of
tests/ros/test_episode.py (the tables are cached in $TMPDIR/wrt-ros-episode-tables, shared with
that test), model arm, object box, the hidden true pose given (sample_seed -1), so an episode
takes seconds.

Parts (docs/faults.md has the measured tables):

kill   For each of sim_arm, belief_estimator, wrt_selector and bag_recorder, one namespace: the
       four nodes and the watcher start, a warm-up episode measures the episode time T, then for
       each of --episodes-per-node episodes: reset the arm, start an episode (service
       /wrt_selector/start_episode), SIGKILL the node at a seeded random moment in [0.05 T,
       0.95 T], restart it at once with the same arguments, and check that the episode ends with
       a final ExecutionStatus (success, or aborted with a detail that names the cause) within
       the selector's timeouts; then a new episode must succeed (recovery), and over a quiet 2 s
       window no node may use more than half a core. A killed recorder's bag is repaired with
       `bag_recorder --reindex`; every bag of the run must open and hold every message the
       watcher received (by topic and header stamp) between the recorder's first message on
       that topic and the bag's last message.
hosts  Two namespaces joined by a veth pair with multicast routed over it (addresses 10.77.0.x
       only inside the namespaces): belief_estimator, wrt_selector and the watcher on one side,
       sim_arm and bag_recorder on the other. Episodes run at 0 %, 5 % and 20 % packet loss
       (nftables on both sides' veth egress: the kernel here has no netem qdisc) and with 100 ms
       delay each way (no kernel tool: a userspace relay between two TUN devices, one in each
       namespace, holds every packet 100 ms). Reports the success rate and the median episode
       time against the no-loss run.
peer   An rclpy process publishes TrajectoryCommands (copies of a real selector's, with fresh
       ids) to sim_arm and belief_estimator, and is SIGKILLed mid-motion, without cleanup. The
       nodes finish what they were doing, log the lost participant when its lease expires
       (RustDDS's `remote_participant_lost`, logged with RUST_LOG), and a new episode with the
       selector succeeds.

--smoke is the CI variant (well under 60 s): one kill (the estimator) with its recovery and the
bag checks, and one two-host episode without loss. Exits 1 if any check failed.
"""

import argparse
import ctypes
import heapq
import json
import os
import random
import re
import select
import shutil
import signal
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NODES = ("sim_arm", "belief_estimator", "wrt_selector", "bag_recorder")
ENV_EXE = {
    "sim_arm": "WRT_SIM_ARM",
    "belief_estimator": "WRT_BELIEF_ESTIMATOR",
    "wrt_selector": "WRT_SELECTOR",
    "bag_recorder": "WRT_BAG_RECORDER",
}
# The line each node logs once it is ready.
UP = {
    "sim_arm": "sim_arm /sim_arm up:",
    "belief_estimator": "belief estimator /belief_estimator up:",
    "wrt_selector": "wrt_selector /wrt_selector up:",
    "bag_recorder": "writing ",
}
OBJECT = "box"
# The hidden true pose (sample_seed -1): 5 mm and 2 degrees off the scene's nominal pose, an
# episode of a few attempts that ends in success (checked by the warm-up episode of every run).
TRUE_POSE = {"true_x": 0.655, "true_y": 0.005, "true_theta": 0.035}
# Four times the shipped playback speed (rad/s of the fastest joint): shorter episodes, the same
# decisions.
JOINT_SPEED = 4.0
# The selector's timeouts in these runs: an episode's longest motion on the coarse set-up is
# well under CONTACT_TIMEOUT.
CONTACT_TIMEOUT = 10.0
BELIEF_TIMEOUT = 5.0
MATCH_TIMEOUT = 15.0
# Every kill episode must end within this of the kill: a wait for a contact, then one for a
# belief, plus the restart itself.
RESTART_ALLOWANCE = 15.0
# The causes an aborted episode's detail may name.
CAUSES = ("restarted", "contact_timeout", "belief_timeout", "match_timeout")
CPU_WINDOW = 2.0
CPU_SPIN = 0.5
EPISODE_DEADLINE = 90.0
# --smoke skips the warm-up episode that measures an episode's time: about this (from the start
# call to the end, on the coarse set-up, debug builds).
SMOKE_EPISODE_S = 3.0
# Topics whose messages start with a std_msgs/Header: compared by header stamp in the bag check.
STAMPED = {
    "/wrt/initial_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand",
    "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
    "/wrt/belief": "wrt_msgs/msg/Belief",
    "/wrt/pose_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "/wrt/execution_status": "wrt_msgs/msg/ExecutionStatus",
    "/wam/joint_states": "sensor_msgs/msg/JointState",
    "/wam/pose": "geometry_msgs/msg/PoseStamped",
    "/bhand/joint_states": "sensor_msgs/msg/JointState",
}
# Messages the watcher received this close to either end of a bag's span are not required in it
# (the recorder and the watcher receive a sample at slightly different moments).
BAG_MARGIN = 0.5
CHUNK_INTERVAL = 1.0
# A node killed while it sends may have given its last sample to one reader (the watcher) and
# not yet to another (the recorder), and a dead writer repairs nothing. A killed node's samples
# stamped this close before its kill are therefore not required in the bag; the check lists
# them apart, as in flight at the kill. (Measured: each sample three runs missed was stamped
# 0.6 to 1.1 ms before the kill of the node that published it, and reached the watcher between
# 0.1 ms before and 5 ms after the kill.)
IN_FLIGHT_S = 0.05
TABLES = Path(os.environ.get("TMPDIR", "/tmp")) / "wrt-ros-episode-tables"
CLK_TCK = os.sysconf("SC_CLK_TCK")


def log(*a):
    print(*a, file=sys.stderr, flush=True)


# ------------------------------------------------------------------ set-up shared by the parts


def coarse(text, section, axes):
    """`text` (a TOML file) with the axes of `[section]` replaced (as tests/ros/test_episode.py)."""
    for axis, (resolution, half) in axes.items():
        line = f"{axis} = {{ resolution = {resolution}, half_extent = {half} }}"
        text, n = re.subn(
            rf"(\[{re.escape(section)}\][^\[]*?)^{axis} = \{{[^}}]*\}}",
            lambda m: m.group(1) + line,
            text,
            count=1,
            flags=re.M | re.S,
        )
        if n != 1:
            sys.exit(f"chaos: no {axis} in [{section}]")
    return text


def coarse_params(d):
    """A params file for the nodes: the shipped files with the episode test's coarse grids."""
    import yaml

    grid = {"x": (0.01, 0.02), "y": (0.01, 0.02), "theta": (0.05, 0.1)}
    tables = d / "tables.toml"
    tables.write_text(coarse((ROOT / "config/tables.toml").read_text(), "relative", grid))
    experiment = d / "experiment.toml"
    experiment.write_text(coarse((ROOT / "config/experiment.toml").read_text(), "grid", grid))
    files = {"tables": str(tables), "experiment": str(experiment)}
    models = dict(files, tables_cache=str(TABLES), object=OBJECT, model="arm")
    params = {
        "/**/sim_arm": {
            "ros__parameters": dict(files, object=OBJECT, sample_seed=-1, joint_speed=JOINT_SPEED, **TRUE_POSE)
        },
        "/**/belief_estimator": {"ros__parameters": dict(models)},
        "/**/wrt_selector": {
            "ros__parameters": dict(
                models,
                command_subscribers=3,
                contact_timeout=CONTACT_TIMEOUT,
                belief_timeout=BELIEF_TIMEOUT,
                match_timeout=MATCH_TIMEOUT,
            )
        },
        "bag_recorder": {"ros__parameters": {"chunk_interval": CHUNK_INTERVAL}},
    }
    path = d / "coarse.yaml"
    path.write_text(yaml.safe_dump(params))
    return path


def executable(name, bin_dir):
    if bin_dir:
        return str(Path(bin_dir) / name)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return os.environ.get(ENV_EXE[name]) or str(target / "debug" / name)


def cpu_seconds(pid):
    """utime + stime of a process, in seconds (None once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


class NodeSet:
    """The node processes of a run: started, killed and restarted by PID, logs per start."""

    def __init__(self, logs, params, bin_dir, prefix=None, env=None):
        self.logs = Path(logs)
        self.params = params
        self.bin_dir = bin_dir
        self.prefix = prefix or {}
        self.env = dict(os.environ, **(env or {}))
        self.procs = {}
        self.starts = {}
        self.bags = []

    def command(self, name):
        own = "config/wrt_selector.yaml" if name == "wrt_selector" else f"config/{name}.yaml"
        cmd = [executable(name, self.bin_dir)]
        if name == "bag_recorder":
            bag = self.logs / f"bag{len(self.bags)}"
            self.bags.append(bag)
            cmd += ["--output", str(bag)]
        cmd += ["--ros-args", "--params-file", own, "--params-file", str(self.params)]
        return self.prefix.get(name, []) + cmd

    def start(self, name):
        n = self.starts.get(name, 0)
        self.starts[name] = n + 1
        path = self.logs / f"{name}.{n}.log"
        with open(path, "w") as f:
            self.procs[name] = subprocess.Popen(
                self.command(name), cwd=ROOT, env=self.env, stdout=f, stderr=subprocess.STDOUT
            )
        self.procs[name].log_path = path
        return self.procs[name]

    def is_up(self, name):
        p = self.procs[name]
        try:
            return UP[name] in p.log_path.read_text(errors="replace")
        except OSError:
            return False

    def dead(self):
        return [n for n, p in self.procs.items() if p.poll() is not None]

    def kill(self, name):
        p = self.procs[name]
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=10)

    def tail(self, name, lines=15):
        p = self.procs.get(name)
        if p is None:
            return ""
        text = p.log_path.read_text(errors="replace").splitlines()
        return "\n".join(text[-lines:])

    def cpu(self, window=CPU_WINDOW):
        """Each node's share of one core over `window` seconds (the caller keeps spinning)."""
        before = {n: cpu_seconds(p.pid) for n, p in self.procs.items()}
        t0 = time.monotonic()
        return before, t0

    def cpu_end(self, mark):
        before, t0 = mark
        dt = time.monotonic() - t0
        out = {}
        for n, p in self.procs.items():
            a, b = before.get(n), cpu_seconds(p.pid)
            out[n] = None if a is None or b is None else round((b - a) / dt, 3)
        return out

    def stop_all(self):
        """SIGINT in reverse start order, SIGKILL after 15 s; returns each node's exit code."""
        codes = {}
        for n, p in reversed(list(self.procs.items())):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for n, p in self.procs.items():
            try:
                codes[n] = p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
                codes[n] = "ignored SIGINT for 15 s"
        return codes


# ------------------------------------------------------------------ the rclpy watcher


class Watcher:
    """rclpy in the run's namespace: statuses, beliefs, the stamps of every header-stamped topic,
    and clients of /sim_arm/reset and /wrt_selector/start_episode."""

    def __init__(self, domain):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from std_srvs.srv import Trigger

        self.rclpy = rclpy
        self.Trigger = Trigger
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("wrt_chaos_watcher", context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        latched = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL,
                             history=HistoryPolicy.KEEP_LAST)
        volatile = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
        self.statuses = []  # (receive time, ExecutionStatus)
        self.beliefs = []  # (receive time, command_id)
        self.commands = []  # (receive time, TrajectoryCommand)
        self.contacts = []  # (receive time, command_id, outcome)
        self.stamps = {t: [] for t in STAMPED}  # topic -> [(receive time, sec, nanosec)]
        transient = {"/wrt/initial_estimate", "/wrt/belief", "/wrt/pose_estimate",
                     "/wrt/execution_status"}
        for topic, type_name in STAMPED.items():
            self.node.create_subscription(
                message_type(type_name), topic, self._on(topic),
                latched if topic in transient else volatile,
            )
        self.reset_client = self.node.create_client(Trigger, "/sim_arm/reset")
        self.start_client = self.node.create_client(Trigger, "/wrt_selector/start_episode")

    def _on(self, topic):
        def cb(m):
            now = time.time()
            self.stamps[topic].append((now, m.header.stamp.sec, m.header.stamp.nanosec))
            if topic == "/wrt/execution_status":
                self.statuses.append((now, m))
            elif topic == "/wrt/belief":
                self.beliefs.append((now, m.command_id))
            elif topic == "/wrt/trajectory_command":
                self.commands.append((now, m))
            elif topic == "/wrt/contact_observation":
                self.contacts.append((now, m.command_id, m.outcome))
        return cb

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while True:
            self.ex.spin_once(timeout_sec=0.02)
            if time.monotonic() >= end:
                return

    def spin_until(self, pred, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.02)
            if pred():
                return True
        return pred()

    def call(self, client, seconds, per_try=5.0):
        """A Trigger call with a timeout per try and retries; None when no reply came within
        `seconds`. A ROS 2 service answers whether or not its reply writer has matched this
        client's reader yet (service_is_ready sees only the request side), and on the lossy
        links of this script a request can be dropped outright, so a client re-sends."""
        end = time.monotonic() + seconds
        if not self.spin_until(client.service_is_ready, seconds):
            return None
        while time.monotonic() < end:
            future = client.call_async(self.Trigger.Request())
            self.spin_until(future.done, min(per_try, max(0.0, end - time.monotonic())))
            if future.done():
                return future.result()
            # A retry after a lost reply: the caller reads "running" / "moving" as it should.
        return None

    def reset(self, seconds=30.0):
        """/sim_arm/reset until accepted (refused while the arm moves; with a given true pose a
        reset twice is harmless), then the estimator's new prior; True when both happened."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            t = time.time()
            r = self.call(self.reset_client, end - time.monotonic())
            if r is None:
                return False
            if r.success:
                got = self.spin_until(
                    lambda: any(c == 0 and at >= t for at, c in self.beliefs),
                    max(0.0, end - time.monotonic()),
                )
                # The selector reads the same prior a moment after the watcher (same host):
                # an episode started on the previous belief would see the prior arrive and abort.
                self.spin(1.0)
                return got
            self.spin(0.5)
        return False

    def start(self, seconds=30.0):
        """/wrt_selector/start_episode until started; (send time, reply message) or None."""
        end = time.monotonic() + seconds
        tried = False
        while time.monotonic() < end:
            t = time.time()
            r = self.call(self.start_client, end - time.monotonic())
            if r is None:
                return None
            if r.success:
                return t, r.message
            if tried and "running" in r.message:
                # The previous try started it; its reply was lost.
                return t, r.message
            tried = "no belief" not in r.message
            self.spin(0.5)
        return None

    def final_after(self, t):
        """The first final status received after `t`: (receive time, status) or None."""
        return next(((at, s) for at, s in self.statuses if at >= t and s.done), None)

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.rclpy.shutdown(context=self.ctx)


def message_type(name):
    """The rclpy class of a `pkg/msg/Type` name."""
    import importlib

    pkg, _, cls = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), cls)


def describe(status):
    if status is None:
        return None
    return {
        "ending": status.ending,
        "success": status.success,
        "attempt": status.attempt,
        "detail": status.detail,
    }


def cause_of(status):
    return next((c for c in CAUSES if c in status.detail), None)


def episode(w, ns, deadline=EPISODE_DEADLINE, reset=True):
    """Reset, start and wait for the end of one unperturbed episode; its record."""
    t0 = time.monotonic()
    if reset and not w.reset():
        return {"ok": False, "why": "sim_arm reset or the new prior did not happen", "dead": ns.dead()}
    started = w.start()
    if started is None:
        return {"ok": False, "why": "start_episode was not accepted", "dead": ns.dead()}
    t, _ = started
    w.spin_until(lambda: w.final_after(t) is not None or ns.dead(), deadline)
    fin = w.final_after(t)
    if fin is None:
        return {"ok": False, "why": f"no final status within {deadline} s", "dead": ns.dead()}
    at, s = fin
    first = next((a for a, x in w.statuses if a >= t and x.attempt == 1), at)
    return {
        "ok": s.success,
        # From the episode's first decision to its end: the service's reply time left out.
        "seconds": round(at - first, 3),
        "from_call_s": round(at - t, 3),
        "with_reset_s": round(time.monotonic() - t0, 3),
        "status": describe(s),
    }


def wait_up(w, ns, names, seconds=60.0):
    w.spin_until(lambda: all(ns.is_up(n) for n in names) or ns.dead(), seconds)
    return [n for n in names if not ns.is_up(n)]


# ------------------------------------------------------------------ bags


def bag_messages(bag):
    """(topic -> [(log time s, sec, nanosec)], number of messages) of the bag folder's .mcap."""
    from mcap.reader import make_reader

    files = list(Path(bag).glob("*.mcap"))
    if len(files) != 1:
        raise ValueError(f"{bag}: {len(files)} .mcap files")
    out = {}
    n = 0
    with open(files[0], "rb") as f:
        reader = make_reader(f)
        for _schema, channel, message in reader.iter_messages():
            n += 1
            if channel.topic in STAMPED:
                # CDR: a 4-byte encapsulation header, then the Header's stamp (int32, uint32).
                little = message.data[1] == 1
                sec, nsec = struct.unpack("<iI" if little else ">iI", message.data[4:12])
                out.setdefault(channel.topic, []).append((message.log_time / 1e9, sec, nsec))
    return out, n


def published_by(node):
    """The topics `node` publishes, from docs/qos.md's endpoint table (the nodes' own tables)."""
    from test_qos import read_table

    return {r["name"] for r in read_table() if r["node"] == node and r["kind"] == "publisher"}


def check_bag(bag, w, bin_dir, killed_at=None, stopped_at=None, writer_kills=()):
    """Opens the bag (after --reindex when its recorder was killed) and compares it with what
    the watcher received; the record. `writer_kills` holds (the topics of a killed publisher,
    its kill times) pairs: their samples in flight at a kill are listed, not required."""
    rec = {"bag": str(bag), "killed": killed_at is not None}
    if killed_at is not None:
        r = subprocess.run([executable("bag_recorder", bin_dir), "--reindex", str(bag)],
                           capture_output=True, text=True, timeout=120)
        rec["reindex"] = (r.stdout + r.stderr).strip()[-300:]
        if r.returncode != 0:
            rec["ok"] = False
            rec["why"] = f"--reindex failed ({r.returncode})"
            return rec
    if not (Path(bag) / "metadata.yaml").is_file():
        rec["ok"], rec["why"] = False, "no metadata.yaml"
        return rec
    try:
        got, n = bag_messages(bag)
    except Exception as e:  # any failure to read the bag is what this check reports
        rec["ok"], rec["why"] = False, f"does not open: {e!r}"
        return rec
    rec["messages"] = n
    if n == 0:
        rec["ok"], rec["why"] = False, "no messages"
        return rec
    last = max(t for v in got.values() for t, _, _ in v)
    rec["last_log_time"] = last
    end = killed_at if killed_at is not None else stopped_at
    if end is not None:
        rec["lost_tail_s"] = round(end - last, 3)
    missing = {}
    for topic, seen in w.stamps.items():
        if topic not in got:
            continue
        first = min(t for t, _, _ in got[topic])
        have = {(s, ns) for _, s, ns in got[topic]}
        want = [(at, s, ns) for at, s, ns in seen if first + BAG_MARGIN <= at <= last - BAG_MARGIN]
        lost = [(at, s, ns) for at, s, ns in want if (s, ns) not in have]
        kills = [k for topics, times in writer_kills if topic in topics for k in times]
        if kills:
            flying = [
                x for x in lost if any(0.0 <= k - (x[1] + x[2] / 1e9) <= IN_FLIGHT_S for k in kills)
            ]
            if flying:
                rec.setdefault("in_flight_at_kill", {})[topic] = len(flying)
                lost = [x for x in lost if x not in flying]
        if lost:
            missing[topic] = {
                "missing": len(lost),
                "expected": len(want),
                # For diagnosis: when the watcher received them, and their stamps.
                "first": [{"received": at, "stamp": s + ns / 1e9} for at, s, ns in lost[:10]],
            }
    rec["missing"] = missing
    ok = not missing
    if killed_at is not None and killed_at - last > CHUNK_INTERVAL + 1.0:
        ok = False
        rec["why"] = f"the bag ends {killed_at - last:.2f} s before the kill (chunk_interval {CHUNK_INTERVAL} s)"
    rec["ok"] = ok
    return rec


# ------------------------------------------------------------------ part 1: kill and restart


def inner_kill(plan):
    """One run in this (isolated) namespace: `plan["episodes"]` kills of `plan["node"]`."""
    domain = int(os.environ["ROS_DOMAIN_ID"])
    logs = Path(plan["logs"])
    rng = random.Random(plan["seed"])
    params = coarse_params(logs)
    ns = NodeSet(logs, params, plan["bin_dir"])
    w = Watcher(domain)
    victims = plan["nodes"]
    rec = {"node": "+".join(victims), "episodes": [], "bags": []}
    try:
        for n in NODES:
            ns.start(n)
        missing = wait_up(w, ns, NODES, 120.0)
        if missing:
            rec["error"] = f"not up: {missing}; dead: {ns.dead()}"
            rec["tails"] = {n: ns.tail(n) for n in NODES}
            return rec
        if plan["warm_up"]:
            warm = episode(w, ns)
            rec["warm_up"] = warm
            if not warm["ok"]:
                rec["error"] = f"the warm-up episode did not succeed: {warm}"
                rec["tails"] = {n: ns.tail(n) for n in NODES}
                return rec
            T = warm["from_call_s"]
        else:
            T = SMOKE_EPISODE_S
        for i in range(plan["episodes"]):
            victim = victims[i % len(victims)]
            e = {"i": i, "node": victim}
            rec["episodes"].append(e)
            if not w.reset():
                e["error"] = "reset or prior failed before the kill episode"
                e["dead"] = ns.dead()
                break
            started = w.start()
            if started is None:
                e["error"] = "start_episode not accepted"
                break
            t_start = started[0]
            delay = rng.uniform(0.05 * T, 0.95 * T)
            e["kill_after_s"] = round(delay, 3)
            w.spin(max(0.0, t_start + delay - time.time()))
            ended_before = w.final_after(t_start) is not None
            kill_t = time.time()
            e["killed_at"] = kill_t
            ns.kill(victim)
            killed_bag = ns.bags[-1] if victim == "bag_recorder" else None
            ns.start(victim)
            e["ended_before_kill"] = ended_before
            bound = CONTACT_TIMEOUT + BELIEF_TIMEOUT + RESTART_ALLOWANCE
            if victim == "wrt_selector" and not ended_before:
                # The node that ends episodes is gone: nothing can publish this one's end.
                e["ending"] = "interrupted (the selector itself was killed)"
                e["ended_ok"] = True
            else:
                w.spin_until(lambda: w.final_after(t_start) is not None, max(0.0, kill_t + bound - time.time()))
                fin = w.final_after(t_start)
                if fin is None:
                    e["ending"] = f"NONE within {bound} s of the kill"
                    e["ended_ok"] = False
                else:
                    at, s = fin
                    e["status"] = describe(s)
                    e["end_after_kill_s"] = round(at - kill_t, 3)
                    e["ending"] = s.ending if s.ending != "aborted" else f"aborted ({cause_of(s)})"
                    e["ended_ok"] = s.success or (s.ending == "aborted" and cause_of(s) is not None) \
                        or s.ending in ("gave_up", "knocked", "infeasible")
            not_up = wait_up(w, ns, [victim], 60.0)
            if not_up:
                e["recovered"] = False
                e["why"] = f"{victim} restarted but not up: {ns.tail(victim)}"
                break
            if killed_bag is not None:
                e["bag"] = check_bag(killed_bag, w, plan["bin_dir"], killed_at=kill_t)
                rec["bags"].append(e["bag"])
            r = episode(w, ns)
            e["recovery"] = r
            e["recovered"] = r["ok"]
            mark = ns.cpu()
            w.spin(CPU_WINDOW)
            e["cpu"] = ns.cpu_end(mark)
            e["dead"] = ns.dead()
            log(f"  {victim} #{i}: kill at {delay:.2f} s -> {e.get('ending')}"
                f"{' (after ' + str(e.get('end_after_kill_s')) + ' s)' if 'end_after_kill_s' in e else ''}; "
                f"recovered {e['recovered']}; cpu {e['cpu']}")
            if e["dead"]:
                e["tails"] = {n: ns.tail(n) for n in e["dead"]}
                break
    finally:
        stop_t = time.time()
        rec["exit_codes"] = ns.stop_all()
        w.spin(0.2)
        if ns.bags:
            writer_kills = [
                (published_by(v), [e["killed_at"] for e in rec["episodes"]
                                   if e.get("node") == v and "killed_at" in e])
                for v in victims
            ]
            rec["bags"].append(check_bag(ns.bags[-1], w, plan["bin_dir"], stopped_at=stop_t,
                                         writer_kills=writer_kills))
        w.close()
    return rec


def summarize_kill(rec):
    eps = rec.get("episodes", [])
    endings = {}
    for e in eps:
        k = e.get("ending", e.get("error", "?"))
        endings[k] = endings.get(k, 0) + 1
    cpu = {}
    for e in eps:
        for n, v in (e.get("cpu") or {}).items():
            if v is not None:
                cpu[n] = max(cpu.get(n, 0.0), v)
    ends = [e["end_after_kill_s"] for e in eps if "end_after_kill_s" in e]
    bags = rec.get("bags", [])
    s = {
        "node": rec["node"],
        "episodes": len(eps),
        "endings": endings,
        "defined_endings": sum(1 for e in eps if e.get("ended_ok")),
        "recovered": sum(1 for e in eps if e.get("recovered")),
        "max_end_after_kill_s": max(ends) if ends else None,
        "max_cpu": cpu,
        "bags_ok": f"{sum(1 for b in bags if b.get('ok'))}/{len(bags)}",
        "error": rec.get("error"),
    }
    s["ok"] = (
        not rec.get("error")
        and s["episodes"] == rec["planned"]
        and s["defined_endings"] == len(eps)
        and s["recovered"] == len(eps)
        and all(v <= CPU_SPIN for v in cpu.values())
        and all(b.get("ok") for b in bags)
    )
    return s


# ------------------------------------------------------------------ part 2: two hosts


LIBC = ctypes.CDLL("libc.so.6", use_errno=True)
CLONE_NEWNET = 0x40000000
TUNSETIFF = 0x400454CA
IFF_TUN = 0x0001
IFF_NO_PI = 0x1000


def setns(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        if LIBC.setns(fd, CLONE_NEWNET) != 0:
            raise OSError(ctypes.get_errno(), f"setns {path}")
    finally:
        os.close(fd)


def tun_in(netns, name):
    """A TUN device `name` created inside network namespace `netns` (this thread returns to
    its own namespace); the fd that reads and writes its packets."""
    own = os.open("/proc/self/ns/net", os.O_RDONLY)
    try:
        setns(f"/run/netns/{netns}")
        fd = os.open("/dev/net/tun", os.O_RDWR)
        import fcntl

        fcntl.ioctl(fd, TUNSETIFF, struct.pack("16sH", name.encode(), IFF_TUN | IFF_NO_PI))
    finally:
        if LIBC.setns(own, CLONE_NEWNET) != 0:
            raise OSError(ctypes.get_errno(), "setns back")
        os.close(own)
    return fd


def relay(a, b, delay_ms, lifetime):
    """The delay link: every packet written to TUN device wrtA (in namespace `a`) comes out of
    wrtB (in `b`) `delay_ms` later, and back. Packets go only between these two devices; the
    queue is bounded; it stops after `lifetime` seconds or on SIGTERM/SIGINT."""
    fa, fb = tun_in(a, "wrtA"), tun_in(b, "wrtB")
    print("ready", flush=True)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    queue = []  # (due, seq, out fd, packet)
    seq = 0
    end = time.monotonic() + lifetime
    dropped = 0
    while not stop and time.monotonic() < end:
        now = time.monotonic()
        while queue and queue[0][0] <= now:
            _, _, out, pkt = heapq.heappop(queue)
            try:
                os.write(out, pkt)
            except OSError:
                pass
        timeout = 0.05 if not queue else max(0.0, min(0.05, queue[0][0] - now))
        try:
            ready, _, _ = select.select([fa, fb], [], [], timeout)
        except InterruptedError:
            continue
        for fd in ready:
            pkt = os.read(fd, 65536)
            if len(queue) >= 100_000:
                dropped += 1
                continue
            seq += 1
            heapq.heappush(queue, (time.monotonic() + delay_ms / 1000, seq, fb if fd == fa else fa, pkt))
    print(f"relay done, {seq} packets, {dropped} dropped for a full queue", flush=True)


def sh(*cmd):
    subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=30)


class TwoHosts:
    """Namespaces A (estimator, selector, watcher) and B (sim_arm, recorder), joined by a veth
    pair or by the delay relay's TUN pair; addresses 10.77.0.1 and .2 exist only inside them."""

    def __init__(self, tag, link, loss, delay_ms, lifetime):
        self.a, self.b = f"wrtchaos-{tag}-a", f"wrtchaos-{tag}-b"
        self.relay = None
        self.made = []
        self.loss = 0
        self.stats = {}
        for n in (self.a, self.b):
            sh("ip", "netns", "add", n)
            self.made.append(n)
            sh("ip", "-n", n, "link", "set", "lo", "up")
        if link == "veth":
            # Created straight inside the namespaces: the host's namespace never holds them.
            sh("ip", "link", "add", "vA", "netns", self.a, "type", "veth", "peer", "name", "vB",
               "netns", self.b)
            devs = ("vA", "vB")
            for n, dev, addr in ((self.a, "vA", "10.77.0.1/24"), (self.b, "vB", "10.77.0.2/24")):
                sh("ip", "-n", n, "addr", "add", addr, "dev", dev)
        else:
            self.relay = subprocess.Popen(
                [sys.executable, __file__, "--relay", json.dumps([self.a, self.b, delay_ms, lifetime])],
                stdout=subprocess.PIPE, text=True,
            )
            line = self.relay.stdout.readline()
            if "ready" not in line:
                raise RuntimeError(f"the delay relay did not start: {line!r}")
            devs = ("wrtA", "wrtB")
            sh("ip", "-n", self.a, "addr", "add", "10.77.0.1", "peer", "10.77.0.2", "dev", "wrtA")
            sh("ip", "-n", self.b, "addr", "add", "10.77.0.2", "peer", "10.77.0.1", "dev", "wrtB")
        for n, dev in ((self.a, devs[0]), (self.b, devs[1])):
            sh("ip", "-n", n, "link", "set", dev, "up", "multicast", "on")
            sh("ip", "-n", n, "route", "add", "224.0.0.0/4", "dev", dev)
            if loss:
                sh("ip", "netns", "exec", n, "nft", "add", "table", "inet", "wrtchaos")
                sh("ip", "netns", "exec", n, "nft",
                   "add chain inet wrtchaos out { type filter hook output priority 0; }")
                sh("ip", "netns", "exec", n, "nft",
                   f"add rule inet wrtchaos out oifname {dev} udp dport 7400-65535 "
                   f"numgen random mod 100 < {loss} counter drop")
        self.loss = loss
        self.stats = {}

    def close(self):
        """Ends the relay, deletes the namespaces; self.stats says what the link did."""
        if self.loss:
            for n in (self.a, self.b):
                out = subprocess.run(["ip", "netns", "exec", n, "nft", "list", "table", "inet",
                                      "wrtchaos"], capture_output=True, text=True, timeout=30)
                m = re.search(r"counter packets (\d+)", out.stdout)
                self.stats[f"dropped leaving {n[-1].upper()}"] = int(m.group(1)) if m else None
        if self.relay is not None:
            self.relay.send_signal(signal.SIGTERM)
            try:
                out, _ = self.relay.communicate(timeout=10)
                self.stats["relay"] = out.strip().splitlines()[-1] if out.strip() else None
            except subprocess.TimeoutExpired:
                self.relay.kill()
                self.relay.wait()
        for n in self.made:
            subprocess.run(["ip", "netns", "delete", n], capture_output=True, timeout=30)


def inner_hosts(plan):
    """In namespace A: the estimator, selector and watcher here, sim_arm and the recorder in B."""
    domain = int(os.environ["ROS_DOMAIN_ID"])
    logs = Path(plan["logs"])
    params = coarse_params(logs)
    other = ["ip", "netns", "exec", plan["b"]]
    ns = NodeSet(logs, params, plan["bin_dir"], prefix={"sim_arm": other, "bag_recorder": other})
    w = Watcher(domain)
    rec = {"condition": plan["condition"], "episodes": []}
    try:
        for n in NODES:
            ns.start(n)
        missing = wait_up(w, ns, NODES, 120.0)
        if missing:
            rec["error"] = f"not up: {missing}; dead: {ns.dead()}"
            rec["tails"] = {n: ns.tail(n) for n in NODES}
            return rec
        for i in range(plan["episodes"]):
            r = episode(w, ns)
            r["i"] = i
            rec["episodes"].append(r)
            log(f"  {plan['condition']} #{i}: {r.get('status', r.get('why'))} in {r.get('seconds')} s")
            if ns.dead():
                rec["error"] = f"dead: {ns.dead()}"
                rec["tails"] = {n: ns.tail(n) for n in ns.dead()}
                break
        mark = ns.cpu()
        w.spin(CPU_WINDOW)
        rec["cpu"] = ns.cpu_end(mark)
    finally:
        stop_t = time.time()
        rec["exit_codes"] = ns.stop_all()
        w.spin(0.2)
        if ns.bags:
            rec["bag"] = check_bag(ns.bags[-1], w, plan["bin_dir"], stopped_at=stop_t)
        w.close()
    return rec


# ------------------------------------------------------------------ part 3: a peer that dies


def peer_publisher(plan):
    """The peer (its own process, so it can die by SIGKILL): publishes the commands in
    plan["commands"] (serialized TrajectoryCommands) one after the other, each once its contact
    arrives, and prints a line when it has sent the last one; then it waits to be killed."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from wrt_msgs.msg import ContactObservation, TrajectoryCommand

    domain = int(os.environ["ROS_DOMAIN_ID"])
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("wrt_chaos_peer", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    pub = node.create_publisher(TrajectoryCommand, "/wrt/trajectory_command", qos)
    answered = set()
    node.create_subscription(ContactObservation, "/wrt/contact_observation",
                             lambda m: answered.add(m.command_id), qos)
    end = time.monotonic() + 60
    while pub.get_subscription_count() < 2 and time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    cmds = [deserialize_message(bytes.fromhex(h), TrajectoryCommand) for h in plan["commands"]]
    for k, c in enumerate(cmds):
        c.command_id = plan["first_id"] + k
        pub.publish(c)
        print(f"sent {c.command_id}", flush=True)
        if k + 1 < len(cmds):
            while c.command_id not in answered and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.02)
    print("sent all", flush=True)
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.1)


def inner_peer(plan):
    """The selector runs one episode (its commands are copied), stops; the peer publishes copies
    and is killed mid-motion; then the nodes must log the lost participant, finish the motion,
    stay idle, and a new selector's episode must succeed."""
    from rclpy.serialization import serialize_message

    domain = int(os.environ["ROS_DOMAIN_ID"])
    logs = Path(plan["logs"])
    params = coarse_params(logs)
    # RustDDS logs each remote participant it drops (lease expired or disposed) at info.
    env = {"RUST_LOG": "rustdds::rtps::dp_event_loop=info"}
    ns = NodeSet(logs, params, plan["bin_dir"], env=env)
    w = Watcher(domain)
    rec = {}
    peer = None
    try:
        for n in NODES:
            ns.start(n)
        missing = wait_up(w, ns, NODES, 120.0)
        if missing:
            rec["error"] = f"not up: {missing}"
            return rec
        rec["first_episode"] = first = episode(w, ns)
        if not first.get("ok"):
            rec["error"] = f"the selector's first episode failed: {first}"
            return rec
        cmds = [serialize_message(c).hex() for _, c in w.commands]
        ns.procs["wrt_selector"].send_signal(signal.SIGINT)
        ns.procs["wrt_selector"].wait(timeout=15)
        if not w.reset():
            rec["error"] = "reset failed"
            return rec
        first_id = 7_000_000_000
        plan_peer = json.dumps({"commands": cmds, "first_id": first_id})
        peer = subprocess.Popen([sys.executable, __file__, "--peer", plan_peer],
                                stdout=subprocess.PIPE, text=True, env=os.environ)
        line = ""
        t_end = time.monotonic() + 90
        while "sent all" not in line and time.monotonic() < t_end:
            line = peer.stdout.readline()
            if not line:
                break
        last_id = first_id + len(cmds) - 1
        # Mid-motion of the last command: a moment after it was sent, before its contact.
        w.spin(0.3)
        contact_before = any(c == last_id for _, c, _ in w.contacts)
        kill_t = time.time()
        peer.send_signal(signal.SIGKILL)
        peer.wait(timeout=10)
        rec["commands_sent"] = len(cmds)
        rec["killed_before_its_last_contact"] = not contact_before
        w.spin_until(lambda: any(c == last_id for _, c, _ in w.contacts), 30)
        got = [at for at, c, _ in w.contacts if c == last_id]
        rec["last_contact_after_kill_s"] = round(got[0] - kill_t, 3) if got else None
        w.spin_until(lambda: any(c == last_id for _, c in w.beliefs), 30)
        b = [at for at, c in w.beliefs if c == last_id]
        rec["belief_including_it_after_kill_s"] = round(b[0] - kill_t, 3) if b else None
        # The lost participant: RustDDS drops it when its lease (rclpy's Fast DDS default is
        # 20 s) runs out, with no SPDP from it.
        noticed = {}
        t_end = time.monotonic() + 60
        watched = ("sim_arm", "belief_estimator", "bag_recorder")
        while len(noticed) < len(watched) and time.monotonic() < t_end:
            w.spin(0.5)
            for n in watched:
                if n not in noticed:
                    t = lost_after(ns.procs[n].log_path, kill_t)
                    if t is not None:
                        noticed[n] = round(t - kill_t, 3)
        rec["noticed_after_s"] = noticed
        mark = ns.cpu()
        w.spin(CPU_WINDOW)
        rec["cpu"] = {n: v for n, v in ns.cpu_end(mark).items() if n != "wrt_selector"}
        ns.start("wrt_selector")
        wait_up(w, ns, ["wrt_selector"], 60)
        rec["next_episode"] = episode(w, ns)
        rec["dead"] = ns.dead()
    finally:
        if peer is not None and peer.poll() is None:
            peer.kill()
            peer.wait()
        rec["exit_codes"] = ns.stop_all()
        w.close()
    rec["ok"] = (
        not rec.get("error")
        and rec.get("last_contact_after_kill_s") is not None
        and rec.get("belief_including_it_after_kill_s") is not None
        and len(rec.get("noticed_after_s", {})) == 3
        and all(v <= CPU_SPIN for v in rec.get("cpu", {}).values() if v is not None)
        and rec.get("next_episode", {}).get("ok", False)
        and not rec.get("dead")
    )
    return rec


def lost_after(path, t):
    """The wall time of the first `remote_participant_lost` line after `t` in a node's log
    (env_logger's RFC 3339 UTC timestamps), or None."""
    from datetime import datetime

    for line in Path(path).read_text(errors="replace").splitlines():
        if "remote_participant_lost" not in line:
            continue
        m = re.match(r"\[(\S+Z)", line)
        if not m:
            continue
        at = datetime.fromisoformat(m.group(1).replace("Z", "+00:00")).timestamp()
        if at >= t:
            return at
    return None


# ------------------------------------------------------------------ the driver (host namespace)


def isolated(mode, plan, domain, timeout):
    """Runs `chaos.py --inner MODE PLAN` inside a fresh namespace of launch-scripts/isolate."""
    out = subprocess.run(
        [str(ROOT / "launch-scripts/isolate"), "--domain", str(domain), "--",
         sys.executable, __file__, "--inner", mode, json.dumps(plan)],
        capture_output=True, text=True, timeout=timeout,
    )
    return parse_inner(out)


def parse_inner(out):
    Path(json.loads(out.args[-1])["logs"], "driver.log").write_text(out.stderr)
    sys.stderr.write(out.stderr)
    try:
        return json.loads(out.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"error": f"the run printed no record (exit {out.returncode}): {out.stderr[-1500:]}"}


def run_kill(a, rng, runs, episodes, results, warm_up=True):
    """One namespace per entry of `runs` (the nodes it kills, in turn)."""
    for k, nodes in enumerate(runs):
        node = "+".join(nodes)
        logs = tempfile.mkdtemp(prefix=f"wrt-chaos-kill-{node}-")
        plan = {"nodes": nodes, "episodes": episodes, "seed": rng.randrange(2**32), "logs": logs,
                "bin_dir": a.bin_dir, "warm_up": warm_up}
        log(f"kill {node}: {episodes} episode(s), logs in {logs}")
        rec = isolated("kill", plan, 10 + k, timeout=120 + episodes * 120)
        rec.setdefault("node", node)
        rec["planned"] = episodes
        rec["logs"] = logs
        rec["summary"] = summarize_kill(rec)
        results["kill"].append(rec)
        log(f"kill {node}: {json.dumps(rec['summary'])}")


CONDITIONS = [
    {"condition": "veth, no loss", "link": "veth", "loss": 0, "delay_ms": 0},
    {"condition": "veth, 5 % loss", "link": "veth", "loss": 5, "delay_ms": 0},
    {"condition": "veth, 20 % loss", "link": "veth", "loss": 20, "delay_ms": 0},
    {"condition": "relay, no delay", "link": "relay", "loss": 0, "delay_ms": 0},
    {"condition": "relay, 100 ms each way", "link": "relay", "loss": 0, "delay_ms": 100},
]


def run_hosts(a, conditions, episodes, results):
    have_nft = shutil.which("nft") is not None
    for k, c in enumerate(conditions):
        if c["loss"] and not have_nft:
            log(f"hosts {c['condition']}: SKIPPED: nft not found (apt-get install nftables); "
                "the kernel has no netem qdisc, so loss needs nftables")
            results["hosts"].append(dict(c, skipped="nft not installed"))
            continue
        logs = tempfile.mkdtemp(prefix="wrt-chaos-hosts-")
        log(f"hosts {c['condition']}: {episodes} episode(s), logs in {logs}")
        timeout = 150 + episodes * 120
        link = None
        try:
            link = TwoHosts(f"{os.getpid()}-{k}", c["link"], c["loss"], c["delay_ms"], timeout + 60)
            plan = dict(c, episodes=episodes, logs=logs, bin_dir=a.bin_dir, b=link.b)
            env = dict(os.environ, ROS_DOMAIN_ID=str(30 + k), WRT_NETNS=link.a)
            out = subprocess.run(
                ["ip", "netns", "exec", link.a, sys.executable, __file__, "--inner", "hosts",
                 json.dumps(plan)],
                capture_output=True, text=True, timeout=timeout, env=env,
            )
            rec = parse_inner(out)
        finally:
            if link is not None:
                link.close()
        rec.update(c)
        rec["link_stats"] = link.stats if link is not None else None
        rec["logs"] = logs
        eps = rec.get("episodes", [])
        times = [e["seconds"] for e in eps if e.get("ok")]
        rec["summary"] = {
            "condition": c["condition"],
            "episodes": len(eps),
            "succeeded": len(times),
            "endings": sorted({(e.get("status") or {}).get("ending") or e.get("why", "?") for e in eps}),
            "clean": all(e.get("ok") or e.get("status") for e in eps),
            "median_s": round(statistics.median(times), 3) if times else None,
            "bag_ok": (rec.get("bag") or {}).get("ok"),
            "link": rec["link_stats"],
            "error": rec.get("error"),
        }
        results["hosts"].append(rec)
        log(f"hosts {c['condition']}: {json.dumps(rec['summary'])}")
    base = next((r["summary"]["median_s"] for r in results["hosts"]
                 if "summary" in r and r["loss"] == 0 and r["delay_ms"] == 0 and r["link"] == "veth"), None)
    for r in results["hosts"]:
        if "summary" in r and base and r["summary"]["median_s"]:
            r["summary"]["vs_no_loss"] = round(r["summary"]["median_s"] / base, 2)


def print_tables(results):
    if results["kill"]:
        print("\nkill and restart")
        print("| node | episodes | endings | defined | recovered | max end after kill (s) | max CPU (cores) | bags ok |")
        print("|---|---|---|---|---|---|---|---|")
        for r in results["kill"]:
            s = r["summary"]
            endings = ", ".join(f"{k}: {v}" for k, v in sorted(s["endings"].items()))
            cpu = ", ".join(f"{k} {v:.2f}" for k, v in sorted(s["max_cpu"].items()))
            print(f"| {s['node']} | {s['episodes']} | {endings} | {s['defined_endings']} | "
                  f"{s['recovered']} | {s['max_end_after_kill_s']} | {cpu} | {s['bags_ok']} |"
                  + (f" ERROR {s['error']}" if s["error"] else ""))
    if results["hosts"]:
        print("\ntwo hosts")
        print("| link | episodes | succeeded | endings | median episode (s) | vs no loss | bag ok |")
        print("|---|---|---|---|---|---|---|")
        for r in results["hosts"]:
            if "skipped" in r:
                print(f"| {r['condition']} | skipped: {r['skipped']} |")
                continue
            s = r["summary"]
            print(f"| {s['condition']} | {s['episodes']} | {s['succeeded']} | {', '.join(map(str, s['endings']))} | "
                  f"{s['median_s']} | {s.get('vs_no_loss')} | {s['bag_ok']} |"
                  + (f" ERROR {s['error']}" if s["error"] else ""))
    if results["peer"]:
        r = results["peer"]
        print("\na peer that disappears")
        for k in ("commands_sent", "killed_before_its_last_contact", "last_contact_after_kill_s",
                  "belief_including_it_after_kill_s", "noticed_after_s", "cpu", "error"):
            if k in r:
                print(f"  {k}: {r[k]}")
        if "next_episode" in r:
            print(f"  next episode: {r['next_episode'].get('status') or r['next_episode']}")


def ok_of(results):
    fails = []
    for r in results["kill"]:
        if not r["summary"]["ok"]:
            fails.append(f"kill {r['node']}")
    for r in results["hosts"]:
        if "summary" in r and (r["summary"]["error"] or not r["summary"]["clean"]
                               or not r["summary"]["bag_ok"]):
            fails.append(f"hosts {r['condition']}")
    if results["peer"] and not results["peer"].get("ok"):
        fails.append("peer")
    return fails


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes-per-node", type=int, default=20)
    ap.add_argument("--episodes-per-link", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--smoke", action="store_true", help="the CI variant: well under 60 s")
    ap.add_argument("--only", choices=["kill", "hosts", "peer"])
    ap.add_argument("--kill", type=lambda v: v.split(","), default=list(NODES),
                    help="the nodes the kill part kills, comma-separated (default: all four)")
    ap.add_argument("--json", help="write every run's record to this file")
    ap.add_argument("--bin-dir", help="the node binaries' folder (default: $WRT_SIM_ARM etc., "
                    "else target/debug)")
    ap.add_argument("--inner", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--relay", help=argparse.SUPPRESS)
    ap.add_argument("--peer", help=argparse.SUPPRESS)
    a = ap.parse_args()

    if a.relay:
        relay(*json.loads(a.relay))
        return 0
    if a.peer:
        if not os.environ.get("WRT_NETNS"):
            sys.exit("chaos: the peer must run inside the run's namespace")
        peer_publisher(json.loads(a.peer))
        return 0
    if a.inner:
        if not os.environ.get("WRT_NETNS"):
            sys.exit("chaos: --inner must run inside the run's namespace")
        mode, plan = a.inner[0], json.loads(a.inner[1])
        rec = {"kill": inner_kill, "hosts": inner_hosts, "peer": inner_peer}[mode](plan)
        print(json.dumps(rec, default=str))
        return 0

    if os.geteuid() != 0:
        sys.exit("chaos: must run as root (it makes network namespaces)")
    if os.environ.get("WRT_NETNS"):
        sys.exit("chaos: run it from the host's namespace, not inside launch-scripts/isolate")
    if a.episodes_per_node < 1 or a.episodes_per_link < 1:
        ap.error("episode counts must be at least 1")
    if a.bin_dir:
        a.bin_dir = str(Path(a.bin_dir).resolve())
    rng = random.Random(a.seed)
    results = {"kill": [], "hosts": [], "peer": None, "seed": a.seed, "smoke": a.smoke}
    t0 = time.monotonic()
    parts = [a.only] if a.only else ["kill", "hosts", "peer"]
    if a.smoke:
        if "kill" in parts:
            run_kill(a, rng, [["belief_estimator", "bag_recorder"]], 2, results, warm_up=False)
        if "hosts" in parts:
            run_hosts(a, CONDITIONS[:1], 1, results)
    else:
        if "kill" in parts:
            run_kill(a, rng, [[n] for n in a.kill], a.episodes_per_node, results)
        if "hosts" in parts:
            run_hosts(a, CONDITIONS, a.episodes_per_link, results)
        if "peer" in parts:
            logs = tempfile.mkdtemp(prefix="wrt-chaos-peer-")
            log(f"peer: logs in {logs}")
            results["peer"] = isolated("peer", {"logs": logs, "bin_dir": a.bin_dir}, 50, timeout=600)
            results["peer"]["logs"] = logs
    results["seconds"] = round(time.monotonic() - t0, 1)
    print_tables(results)
    fails = ok_of(results)
    print(f"\n{round(time.monotonic() - t0)} s; " + ("all checks passed" if not fails else f"FAILED: {fails}"))
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=1, default=str))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
