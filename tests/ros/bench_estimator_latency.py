"""Latency of the belief_estimator: from a ContactObservation published by rclpy to the
/wrt/belief that answers it, against an rclpy-to-rclpy echo round trip measured in the same run.

Not a pytest test (the file name keeps pytest away): a benchmark that needs DDS, so it runs inside
launch-scripts/isolate with the test venv:

    cargo build --release -p wrt_nodes --bin belief_estimator
    launch-scripts/isolate -- .venv/bin/python tests/ros/bench_estimator_latency.py \
        [--estimator target/release/belief_estimator] [--count 1000] [--batch 50] [--smoke]

With `--model probe` (the default) the estimator runs the probe backend (config/belief_estimator.yaml,
config/demo.toml). In batches of --batch: rclpy publishes an initial estimate (a fresh prior, not
timed), the batch's TrajectoryCommands (not timed), then each ContactObservation alone, timing
from just before publish() to the callback of the /wrt/belief that follows it (the node publishes
exactly one per accepted contact; the readings alternate push_x_middle after 0.24 m and push_y
after 0.215 m, the numbers of the estimator_expect example).

With `--model arm --contacts FILE` it runs the arm backend (`-p model:=arm`, the object FILE
names; its tables from the cache, as the node finds them) on what the arm_contacts example wrote
to FILE: the initial estimate of the experiment's widest prior, then batch after batch (one true
pose each, cycled until --count) the commands of every feasible WRT placed at the prior's mean
and their noise-free contacts, published as above, the first contact of each batch on the
widest prior:

    cargo run --release -p wrt_nodes --example arm_contacts -- pitcher > /tmp/arm_contacts.json
    launch-scripts/isolate -- .venv/bin/python tests/ros/bench_estimator_latency.py \
        --model arm --contacts /tmp/arm_contacts.json

After each batch, the same number of echo round trips: a ContactObservation published on
/bench/ping, echoed by a second rclpy node in its own process on /bench/pong, timed to the
callback of the echo; then one Belief with as many cells as the batch's first answer, sent by a
third rclpy process over UDP only (as the estimator's beliefs travel) and timed one way by its
wall-clock stamp: the transport's own cost of a belief that large (`belief_sized_transport`).

Prints one JSON object on stdout: p50, p99, mean and count of the answers and the echoes in ms,
their ratios; the same for the first contact of each batch and the rest; the node's own share of
each answer, from taking the contact to handing the belief to DDS, as its log line for the update
gives it (`node_share`), and the rest, DDS both ways and rclpy (`beyond_node_share`, also for the
first of each batch alone); issue 15's target (`target`: the probe's p99 within the echo's + 2 ms,
the arm's within the node's share + 2 ms); each answer split at its belief's header stamp, which
the node takes once the update is done (`contact_to_stamp`, `stamp_to_callback`); the answering
beliefs' cell counts; the five slowest answers with their cells and those splits. A readable
summary goes to stderr; exits 1 if an answer did not come within --timeout. `--smoke` (a few
observations, for CI: it checks that the bench runs, not how fast) is `--count 4 --batch 2
--warmup 2`.

The initial estimate is published reliable and transient local, as the estimator subscribes to
it (docs/qos.md): a volatile publisher is refused for DURABILITY and nothing arrives. The rclpy
participant starts only once the estimator has logged that it is up.
"""

import argparse
import array
import json
import math
import os
import re
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rclpy  # noqa: E402
from conftest import ROOT, NodeProcess  # noqa: E402
from geometry_msgs.msg import PoseWithCovarianceStamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.serialization import deserialize_message  # noqa: E402
from rclpy.qos import (  # noqa: E402
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from wrt_msgs.msg import Belief, ContactObservation, TrajectoryCommand  # noqa: E402

RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
# The echo's two topics, both ends: transient local, so that a ping or a pong written before its
# reader has matched the writer (discovery finishes on each side at its own time; the graph
# listing shows a peer before DDS has matched it) is delivered on the match instead of lost.
# Volatile, a first ping could vanish and the bench wait out its timeout (seen once in CI).
ECHO = QoSProfile(
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
# One belief-sized sample at a time (the bench waits for each before asking for the next),
# transient local for the reason the echo's topics are.
SIZED = QoSProfile(
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
LATCHED = QoSProfile(
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
# (WRT, reading after m) of the estimator_expect example; estimates at the prior's mean.
READINGS = [("push_x_middle", 0.24), ("push_y", 0.215)]
PRIOR = (0.6, 0.0, 0.0, (0.03, 0.03, 0.157))


def estimate_msg():
    x, y, _, std = PRIOR
    m = PoseWithCovarianceStamped()
    m.header.frame_id = "wam/base_link"
    m.pose.pose.position.x = x
    m.pose.pose.position.y = y
    m.pose.pose.orientation.w = 1.0
    cov = [0.0] * 36
    cov[0], cov[7], cov[35] = std[0] ** 2, std[1] ** 2, std[2] ** 2
    m.pose.covariance = cov
    return m


def command_msg(command_id, wrt):
    m = TrajectoryCommand()
    m.command_id = command_id
    m.wrt_name = wrt
    m.estimated_pose.x, m.estimated_pose.y, m.estimated_pose.theta = PRIOR[:3]
    m.guarded = True
    return m


def contact_msg(command_id, distance):
    m = ContactObservation()
    m.command_id = command_id
    m.outcome = ContactObservation.OUTCOME_CONTACT
    m.joint_names = ["probe_travel"]
    m.joint_positions = [distance]
    m.sensor_names = ["tip"]
    m.touched = [True]
    m.forces = [1.0]
    return m


def belief_source(domain):
    """The transport's own cost of a belief, for comparison: on every /bench/belief_request
    (its command_id a cell count) publishes a Belief of that many cells stamped with the wall
    clock on /bench/belief_sized, until SIGINT/SIGTERM. Run with FASTDDS_BUILTIN_TRANSPORTS=UDPv4,
    so that it reaches the bench over UDP as the estimator's beliefs do (RustDDS has no shared
    memory transport), not through Fast DDS's shared memory."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("bench_belief_source", context=ctx)
    pub = node.create_publisher(Belief, "/bench/belief_sized", SIZED)

    def send(request):
        n = request.command_id
        m = Belief()
        m.cell_indices = array.array("I", range(n))
        m.probabilities = array.array("d", [1.0 / max(n, 1)] * n)
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(time.time_ns(), 10**9)
        pub.publish(m)

    node.create_subscription(ContactObservation, "/bench/belief_request", send, ECHO)
    spin_until_stopped(ctx, node)


def spin_until_stopped(ctx, node):
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    while not stop:
        ex.spin_once(timeout_sec=0.05)
    ex.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def pong(domain):
    """The echo node: publishes back every /bench/ping on /bench/pong until SIGINT/SIGTERM."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("bench_pong", context=ctx)
    pub = node.create_publisher(ContactObservation, "/bench/pong", ECHO)
    node.create_subscription(ContactObservation, "/bench/ping", pub.publish, ECHO)
    spin_until_stopped(ctx, node)


def stamp_ns(header):
    """A header's stamp on the wall clock, in nanoseconds."""
    return header.stamp.sec * 10**9 + header.stamp.nanosec


def sized(b, cells, procs):
    """One belief of `cells` cells from the belief source, its one-way time kept."""
    seen = len(b.sized_ms)
    b.request_pub.publish(contact_msg(cells, 0.0))
    b.spin_until(lambda: len(b.sized_ms) > seen, f"a belief of {cells} cells", procs)


class Bench:
    def __init__(self, domain, timeout):
        self.timeout = timeout
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        n = self.node = rclpy.create_node("bench_latency", context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(n)
        self.beliefs, self.pongs, self.belief_cells = [], [], []
        # Wall clock (the node's stamps are on it) of each belief's header stamp and callback.
        self.belief_stamp_ns, self.belief_arrival_ns = [], []
        n.create_subscription(Belief, "/wrt/belief", self.on_belief, LATCHED)
        n.create_subscription(
            ContactObservation, "/bench/pong", lambda _: self.pongs.append(time.perf_counter()), ECHO
        )
        self.estimate_pub = n.create_publisher(PoseWithCovarianceStamped, "/wrt/initial_estimate", LATCHED)
        self.command_pub = n.create_publisher(TrajectoryCommand, "/wrt/trajectory_command", RELIABLE)
        self.contact_pub = n.create_publisher(ContactObservation, "/wrt/contact_observation", RELIABLE)
        self.ping_pub = n.create_publisher(ContactObservation, "/bench/ping", ECHO)
        self.sized_ms = []
        self.request_pub = n.create_publisher(ContactObservation, "/bench/belief_request", ECHO)
        n.create_subscription(Belief, "/bench/belief_sized", self.on_sized, SIZED)

    def on_belief(self, msg):
        self.beliefs.append(time.perf_counter())
        self.belief_arrival_ns.append(time.time_ns())
        self.belief_stamp_ns.append(stamp_ns(msg.header))
        self.belief_cells.append(len(msg.cell_indices))

    def on_sized(self, msg):
        self.sized_ms.append((time.time_ns() - stamp_ns(msg.header)) * 1e-6)

    def spin_until(self, pred, what, procs):
        deadline = time.monotonic() + self.timeout
        while not pred():
            if time.monotonic() > deadline:
                raise TimeoutError(f"timed out waiting for {what}")
            for p in procs:
                if p.poll() is not None:
                    raise RuntimeError(f"{p.args[0]} exited with status {p.returncode}")
            self.ex.spin_once(timeout_sec=0.05)

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.01)

    def timed(self, publish, arrivals, what, procs):
        """Seconds from just before `publish()` to the callback of the next arrival."""
        seen = len(arrivals)
        t0 = time.perf_counter()
        publish()
        self.spin_until(lambda: len(arrivals) > seen, what, procs)
        return arrivals[seen] - t0

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


NODE_SHARE = re.compile(r"belief updated from command \d+: .* published ([0-9.]+) ms after its contact")


def percentile(xs, q):
    """The q-quantile by the nearest-rank rule (p99 of 1000 samples is the 990th smallest)."""
    s = sorted(xs)
    k = max(0, min(len(s) - 1, math.ceil(q * len(s)) - 1))
    return s[k]


def summary(xs):
    return {
        "p50_ms": round(percentile(xs, 0.50) * 1e3, 3),
        "p99_ms": round(percentile(xs, 0.99) * 1e3, 3),
        "mean_ms": round(statistics.fmean(xs) * 1e3, 3),
        "n": len(xs),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--estimator", default=None, help="default: target/release/belief_estimator")
    ap.add_argument("--count", type=int, default=1000, help="observations (and echoes) timed")
    ap.add_argument("--batch", type=int, default=50, help="contacts per prior")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per answer")
    ap.add_argument("--warmup", type=int, default=20, help="untimed echoes first")
    ap.add_argument("--smoke", action="store_true", help="--count 4 --batch 2 --warmup 2")
    ap.add_argument("--model", choices=["probe", "arm"], default="probe", help="the estimator's backend")
    ap.add_argument("--contacts", help="--model arm: the arm_contacts example's output")
    ap.add_argument("--ready-timeout", type=float, default=600.0,
                    help="seconds for the estimator to come up (the arm's tables load, or build when missing)")
    ap.add_argument("--pong", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--belief-source", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.smoke:
        a.count, a.batch, a.warmup = 4, 2, 2
    if not os.environ.get("WRT_NETNS"):
        sys.exit("run inside launch-scripts/isolate (WRT_NETNS unset): refusing to open DDS")
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    if a.pong:
        pong(domain)
        return
    if a.belief_source:
        belief_source(domain)
        return
    estimator = a.estimator or str(ROOT / "target/release/belief_estimator")
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    cmd = [estimator, "--ros-args", "--params-file", "config/belief_estimator.yaml"]
    if a.model == "arm":
        if not a.contacts:
            sys.exit("bench_estimator_latency: --model arm needs --contacts (the arm_contacts example's output)")
        arm = json.loads(Path(a.contacts).read_text())
        cmd += ["-p", "model:=arm", "-p", f"object:={arm['object']}"]
        batches = [
            [(deserialize_message(bytes.fromhex(p["command"]), TrajectoryCommand),
              deserialize_message(bytes.fromhex(p["contact"]), ContactObservation)) for p in b["pairs"]]
            for b in arm["batches"]
        ]
        estimate = deserialize_message(bytes.fromhex(arm["estimate"]), PoseWithCovarianceStamped)
    else:
        batches, estimate = None, estimate_msg()
    est = NodeProcess(cmd, env)
    try:
        est.wait_ready(" up: ", a.ready_timeout)
    except RuntimeError as e:
        est.stop()
        sys.exit(f"bench_estimator_latency: {e}")
    echo = subprocess.Popen([sys.executable, __file__, "--pong"], env=env)
    source = subprocess.Popen(
        [sys.executable, __file__, "--belief-source"],
        env=dict(env, FASTDDS_BUILTIN_TRANSPORTS="UDPv4"),
    )
    procs = [est.proc, echo, source]
    b = Bench(domain, a.timeout)
    estimator_s, echo_s = [], []
    # The first contact of a batch updates the prior; its belief is the largest of the batch.
    answer_cells = []
    # Each answer split at its belief's stamp, which the node takes once the update is done:
    # the contact's delivery and the update before it, the belief's outputs, encoding,
    # transport and rclpy's decoding after it.
    to_stamp_s, from_stamp_s = [], []
    # Each answer's place in its batch (0: the first, on the prior).
    batch_index = []
    try:
        inputs = [b.estimate_pub, b.command_pub, b.contact_pub]
        b.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in inputs)
            and b.node.count_publishers("/wrt/belief") > 0
            and b.ping_pub.get_subscription_count() > 0
            and b.node.count_publishers("/bench/pong") > 0
            and b.request_pub.get_subscription_count() > 0
            and b.node.count_publishers("/bench/belief_sized") > 0,
            "the estimator's, the echo node's and the belief source's endpoints",
            procs,
        )
        # The first echoes pay for discovery's last handshakes; not timed.
        for _ in range(a.warmup):
            b.timed(lambda: b.ping_pub.publish(contact_msg(0, 0.0)), b.pongs, "a warm-up echo", procs)
        sized(b, 1000, procs)
        b.sized_ms.clear()
        next_id, batch = 1, 0
        while len(estimator_s) < a.count:
            n = min(a.batch, a.count - len(estimator_s))
            if batches is None:
                ids = list(range(next_id, next_id + n))
                next_id += n
                pairs = [
                    (command_msg(i, READINGS[i % 2][0]), contact_msg(i, READINGS[i % 2][1])) for i in ids
                ]
            else:
                pairs = batches[batch % len(batches)][:n]
                batch += 1
            b.timed(lambda: b.estimate_pub.publish(estimate), b.beliefs, "the prior's belief", procs)
            for command, _ in pairs:
                b.command_pub.publish(command)
                b.spin_for(0.002)
            # Every command must be in before its contact (the node reads the two topics in any
            # order), and placed: the arm moves between a command and its contact.
            b.spin_for(0.3)
            for k, (_, c) in enumerate(pairs):
                sent_ns = time.time_ns()
                estimator_s.append(
                    b.timed(lambda: b.contact_pub.publish(c), b.beliefs,
                            f"the belief answering {c.command_id}", procs)
                )
                batch_index.append(k)
                answer_cells.append(b.belief_cells[-1])
                to_stamp_s.append((b.belief_stamp_ns[-1] - sent_ns) * 1e-9)
                from_stamp_s.append((b.belief_arrival_ns[-1] - b.belief_stamp_ns[-1]) * 1e-9)
            for _, c in pairs:
                echo_s.append(b.timed(lambda: b.ping_pub.publish(c), b.pongs,
                                      f"echo {c.command_id}", procs))
            # The transport's own cost of the batch's largest belief: as many cells, rclpy to
            # rclpy over UDP.
            sized(b, answer_cells[-len(pairs)], procs)
    except (TimeoutError, RuntimeError) as e:
        print(
            f"bench_estimator_latency: {e}; {len(estimator_s)} observations timed\n"
            f"estimator log:\n{est.log()}",
            file=sys.stderr,
        )
        sys.exit(1)
    finally:
        b.close()
        for p in (echo, source):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        est.stop()
        for p in (echo, source):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()

    # The node's own share of each answer, from its log in the same run: from taking the
    # contact to the belief handed to DDS (the update, the belief message, its encoding).
    shares = [float(m.group(1)) * 1e-3 for m in map(NODE_SHARE.search, est.lines) if m]
    if len(shares) != len(estimator_s):
        sys.exit(
            f"bench_estimator_latency: {len(shares)} updates logged for {len(estimator_s)} answers"
        )
    beyond_s = [t - n for t, n in zip(estimator_s, shares)]
    def of_batch(xs, first):
        return [x for x, k in zip(xs, batch_index) if (k == 0) == first]

    first_s, rest_s = of_batch(estimator_s, True), of_batch(estimator_s, False)
    first_beyond_s = of_batch(beyond_s, True)
    e, r = summary(estimator_s), summary(echo_s)
    node = summary(shares)
    # Issue 15's targets: the probe's p99 within the echo's + 2 ms; the arm's within its own
    # update and outputs (the node's share) + 2 ms.
    bound = (node if a.model == "arm" else r)["p99_ms"] + 2.0
    result = {
        "estimator": e,
        "echo": r,
        "ratio_p50": round(e["p50_ms"] / r["p50_ms"], 2),
        "ratio_p99": round(e["p99_ms"] / r["p99_ms"], 2),
        "first_of_batch": summary(first_s),
        "rest_of_batch": summary(rest_s) if rest_s else None,
        "answer_cells": {"p50": percentile(answer_cells, 0.5), "max": max(answer_cells)},
        "node_share": node,
        "beyond_node_share": summary(beyond_s),
        "beyond_node_share_first_of_batch": summary(first_beyond_s),
        "belief_sized_transport": summary([ms * 1e-3 for ms in b.sized_ms]),
        "target": {
            "p99_within_ms": round(bound, 3),
            "of": "node_share p99 + 2 ms" if a.model == "arm" else "echo p99 + 2 ms",
            "met": e["p99_ms"] <= bound,
        },
        "contact_to_stamp": summary(to_stamp_s),
        "stamp_to_callback": summary(from_stamp_s),
        "slowest": [
            {
                "ms": round(t * 1e3, 3),
                "cells": n,
                "node_share_ms": round(share * 1e3, 3),
                "contact_to_stamp_ms": round(before * 1e3, 3),
                "stamp_to_callback_ms": round(after * 1e3, 3),
            }
            for t, n, share, before, after in sorted(
                zip(estimator_s, answer_cells, shares, to_stamp_s, from_stamp_s), reverse=True
            )[:5]
        ],
        "count": len(estimator_s),
        "smoke": a.smoke,
        "model": a.model,
        "estimator_binary": estimator,
    }
    err = sys.stderr
    print(f"contact -> belief  p50 {e['p50_ms']:.3f} ms  p99 {e['p99_ms']:.3f} ms  (n={e['n']})", file=err)
    print(f"echo round trip    p50 {r['p50_ms']:.3f} ms  p99 {r['p99_ms']:.3f} ms  (n={r['n']})", file=err)
    print(f"ratio              p50 {result['ratio_p50']:.2f}x  p99 {result['ratio_p99']:.2f}x", file=err)
    print(f"node's own share   p50 {node['p50_ms']:.3f} ms  p99 {node['p99_ms']:.3f} ms", file=err)
    f, z = result["beyond_node_share_first_of_batch"], result["belief_sized_transport"]
    print(f"beyond the node    p50 {f['p50_ms']:.3f} ms  p99 {f['p99_ms']:.3f} ms "
          f"(first of each batch; rclpy to rclpy, as many cells, over UDP: "
          f"p50 {z['p50_ms']:.3f} ms  p99 {z['p99_ms']:.3f} ms)", file=err)
    t = result["target"]
    print(f"target             p99 within {t['p99_within_ms']:.3f} ms ({t['of']}): "
          f"{'met' if t['met'] else 'not met'}", file=err)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
