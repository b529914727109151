"""The node set under load: sim_arm streaming its state at 1 kHz with the bag recorder on, and the
belief_estimator answering contacts at 100 Hz, all at once.

Not a pytest test (the file name keeps pytest away): a benchmark that needs DDS, so it runs inside
launch-scripts/isolate with the test venv:

    cargo build --release -p wrt_nodes
    launch-scripts/isolate -- .venv/bin/python tests/ros/bench_load.py \
        [--bin-dir target/release] [--seconds 10] [--rate-hz 1000] [--contact-hz 100] [--smoke]

- sim_arm (config/sim_arm.yaml, `-p joint_state_rate_hz:=RATE`) publishes /wam/joint_states,
  /bhand/joint_states, /wam/pose and /tf (its 15 moving link frames) at RATE; its initial
  estimate is remapped away from the estimator's. On SIGINT it logs how many it published on
  each; the bag recorder, recording the four, must hold exactly that many.
- The belief_estimator (the probe backend, config/belief_estimator.yaml) gets a prior, then from
  rclpy a ContactObservation every 1/CONTACT_HZ s, its TrajectoryCommand one period before (the
  readings of tests/ros/bench_estimator_latency.py, alternating), each answered by a /wrt/belief
  naming it (`command_id`). Keeping up means every contact is answered, none waited (below), and
  the latency of the last quarter of the window is that of the first: a growing queue would show
  as a growing latency.
- Never more than the estimator's `queue_depth` (config/belief_estimator.yaml) contacts are
  unanswered: a reliable, volatile subscription holds that many, and KEEP_LAST drops the oldest
  of any more while the node is busy (a debug estimator on a loaded machine spends seconds on
  the wide prior's first updates: "rclpy missed /wrt/belief answers"). A contact due while the
  queue is full waits (`held_back`): a failure, except with --smoke, where only that the bench
  runs is checked, not how fast. A loss the estimator reports (its `lost N message(s)` warning)
  fails in both modes.
- CPU per node: user + system time from /proc/PID/stat over the load window, as a share of one
  core.

Prints one JSON object on stdout; exits 1 if a state message was not recorded, a contact not
answered or reported lost, or (without --smoke) a contact held back. `--smoke` (for CI: it
checks that the bench runs, not how fast) is `--seconds 3`.
"""

import argparse
import json
import math
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rclpy  # noqa: E402
from bench_estimator_latency import LATCHED, READINGS, RELIABLE, command_msg, contact_msg, estimate_msg  # noqa: E402
from conftest import ROOT, NodeProcess  # noqa: E402
from geometry_msgs.msg import PoseWithCovarianceStamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from wrt_msgs.msg import Belief, ContactObservation, TrajectoryCommand  # noqa: E402

STATE_TOPICS = ["/wam/joint_states", "/bhand/joint_states", "/wam/pose", "/tf"]
# The belief_estimator's frame on /tf (nodes/src/tf.rs), not one of sim_arm's state messages.
ESTIMATE_FRAME = "wrt/object_estimate"
TICK = os.sysconf("SC_CLK_TCK")
ESTIMATOR_PARAMS = "config/belief_estimator.yaml"
# The estimator's warning for messages its subscription dropped (nodes/src/wire.rs `lost`).
LOST = re.compile(r"lost (\d+) message\(s\) on (\S+)")


def queue_depth(params_file):
    """The belief_estimator's `queue_depth` in `params_file` (ROS 2 params-file layout)."""
    params = yaml.safe_load((ROOT / params_file).read_text())
    return int(next(iter(params.values()))["ros__parameters"]["queue_depth"])


def cpu_seconds(pid):
    """User + system CPU time of process `pid` so far, seconds."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def percentile(xs, q):
    s = sorted(xs)
    return s[max(0, min(len(s) - 1, math.ceil(q * len(s)) - 1))]


def summary(xs):
    return {
        "p50_ms": round(percentile(xs, 0.5) * 1e3, 3),
        "p99_ms": round(percentile(xs, 0.99) * 1e3, 3),
        "n": len(xs),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin-dir", default=str(ROOT / "target/release"))
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rate-hz", type=float, default=1000.0, help="sim_arm's joint_state_rate_hz")
    ap.add_argument("--contact-hz", type=float, default=100.0)
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds for a node to come up")
    ap.add_argument("--smoke", action="store_true", help="--seconds 3")
    a = ap.parse_args()
    if a.smoke:
        # Long enough for sim_arm's checkpoints (every 1000 messages) to fall after the
        # recorder's first message, on debug builds too.
        a.seconds = 3.0
    if not os.environ.get("WRT_NETNS"):
        sys.exit("run inside launch-scripts/isolate (WRT_NETNS unset): refusing to open DDS")
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    bins = Path(a.bin_dir)
    depth = queue_depth(ESTIMATOR_PARAMS)

    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "load"
        rec = NodeProcess(
            [str(bins / "bag_recorder"), "--output", str(bag), "--topics", ",".join(STATE_TOPICS)], env
        )
        est = NodeProcess(
            [str(bins / "belief_estimator"), "--ros-args", "--params-file", ESTIMATOR_PARAMS], env
        )
        procs = [rec, est]
        try:
            rec.wait_ready("writing ", a.timeout)
            est.wait_ready(" up: ", a.timeout)
            # Up after the recorder, so that the recorder has matched it before its first sample.
            arm = NodeProcess(
                [
                    str(bins / "sim_arm"), "--ros-args", "--params-file", "config/sim_arm.yaml",
                    "-p", f"joint_state_rate_hz:={a.rate_hz}",
                    "-r", "/wrt/initial_estimate:=/load/sim_arm_estimate",
                ],
                env,
            )
            procs.append(arm)
            arm.wait_ready(" up: ", a.timeout)
            # The recorder subscribes to a topic once it has discovered its publisher.
            for t in STATE_TOPICS:
                rec.wait_ready(f"recording {t} ", a.timeout)
        except RuntimeError as e:
            for p in procs:
                p.stop()
            sys.exit(f"bench_load: {e}")

        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=domain)
        node = rclpy.create_node("bench_load", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        answered, priors = {}, []

        def on_belief(m):
            if m.command_id == 0:
                priors.append(time.perf_counter())
            else:
                answered.setdefault(m.command_id, time.perf_counter())

        # Deep enough to hold every belief of the window: a depth-1 history would let rclpy drop
        # answers it has not taken yet at 100 Hz.
        deep = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL, history=HistoryPolicy.KEEP_LAST)
        node.create_subscription(Belief, "/wrt/belief", on_belief, deep)
        estimate_pub = node.create_publisher(PoseWithCovarianceStamped, "/wrt/initial_estimate", LATCHED)
        command_pub = node.create_publisher(TrajectoryCommand, "/wrt/trajectory_command", RELIABLE)
        contact_pub = node.create_publisher(ContactObservation, "/wrt/contact_observation", RELIABLE)

        def spin_until(pred, what, seconds):
            deadline = time.monotonic() + seconds
            while not pred():
                if time.monotonic() > deadline:
                    raise TimeoutError(f"timed out waiting for {what}")
                for p in procs:
                    if p.proc.poll() is not None:
                        raise RuntimeError(f"{p.cmd[0]} exited ({p.proc.returncode}):\n{p.log()}")
                ex.spin_once(timeout_sec=0.01)

        sent, commanded = {}, set()
        held_back, held_seconds = 0, 0.0
        try:
            spin_until(
                lambda: all(p.get_subscription_count() > 0 for p in (estimate_pub, command_pub, contact_pub))
                and node.count_publishers("/wrt/belief") > 0,
                "the estimator's endpoints",
                a.timeout,
            )
            # One prior for the whole window: the alternating readings keep every update possible.
            # The first command goes before it, well ahead of its contact, as every later one
            # goes a period ahead of its own (the node reads the two topics in any order and
            # refuses a contact for a command it has not received: the latency bench waits the
            # same 0.3 s).
            command_pub.publish(command_msg(1, READINGS[1][0]))
            commanded.add(1)
            estimate_pub.publish(estimate_msg())
            spin_until(lambda: priors, "the prior's belief", a.timeout)
            end = time.monotonic() + 0.3
            while time.monotonic() < end:
                ex.spin_once(timeout_sec=0.01)
            pids = {"sim_arm": arm.proc.pid, "belief_estimator": est.proc.pid, "bag_recorder": rec.proc.pid}
            cpu0 = {n: cpu_seconds(p) for n, p in pids.items()}
            t0 = time.monotonic()
            next_id, next_at = 1, t0
            while (now := time.monotonic()) < t0 + a.seconds:
                if now < next_at:
                    ex.spin_once(timeout_sec=max(0.0, next_at - now))
                    continue
                i = next_id
                if len(sent) - sum(1 for j in sent if j in answered) >= depth:
                    # The estimator's queue is full: one more would drop the oldest unread.
                    held_back += 1
                    held_from = time.monotonic()
                    spin_until(lambda: len(sent) - sum(1 for j in sent if j in answered) < depth,
                               "room in the estimator's queue", a.timeout)
                    held_seconds += time.monotonic() - held_from
                    # The schedule starts again from here, rather than catching up in a burst.
                    next_at = time.monotonic()
                    continue
                # Each command one period before its contact (the arm runs in between): the node
                # reads the two topics in any order, and refuses a contact for a command it has
                # not received.
                for j in (i, i + 1):
                    if j not in commanded:
                        command_pub.publish(command_msg(j, READINGS[j % 2][0]))
                        commanded.add(j)
                sent[i] = time.perf_counter()
                contact_pub.publish(contact_msg(i, READINGS[i % 2][1]))
                next_id += 1
                next_at += 1.0 / a.contact_hz
            window = time.monotonic() - t0
            cpu = {n: round(100 * (cpu_seconds(p) - cpu0[n]) / window, 1) for n, p in pids.items()}
            spin_until(lambda: all(i in answered for i in sent), "the last contacts' beliefs", a.timeout)
        except (TimeoutError, RuntimeError) as e:
            missing = [i for i in sent if i not in answered]
            warnings = "\n".join([line for line in est.lines if "WARN" in line][-10:])
            print(f"bench_load: {e}; unanswered: {missing[:20]}\nestimator warnings:\n{warnings}", file=sys.stderr)
            ex.shutdown()
            node.destroy_node()
            rclpy.shutdown(context=ctx)
            for p in procs:
                p.stop()
            sys.exit(1)
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        arm_code = arm.stop(timeout=30)
        est.stop()
        summary_line = [line for line in arm.lines if "shutting down: " in line and "published" in line]
        # The recorder goes last, once sim_arm has let its last samples be repaired.
        rec_code = rec.stop(timeout=30)
        if arm_code != 0 or rec_code != 0 or not summary_line:
            sys.exit(f"bench_load: sim_arm ({arm_code}) or the recorder ({rec_code}) failed:\n{arm.log()}\n{rec.log()}")
        published = int(re.search(r"shutting down: (\d+) messages published", summary_line[-1]).group(1))
        marks = [(int(n), int(sec) * 10**9 + int(ns))
                 for n, sec, ns in re.findall(r"(\d+)@(\d+)\.(\d{9})", summary_line[-1])]
        stamps = {t: [] for t in STATE_TOPICS}
        with AnyReader([bag]) as reader:
            for c, _, raw in reader.messages():
                m = reader.deserialize(raw, c.msgtype)
                if c.topic == "/tf":
                    # The estimator's frame shares the topic; sim_arm's are counted. A TFMessage
                    # has no header: its transforms carry the joint states' stamp.
                    if m.transforms[0].child_frame_id == ESTIMATE_FRAME:
                        continue
                    h = m.transforms[0].header
                else:
                    h = m.header
                stamps[c.topic].append(h.stamp.sec * 10**9 + h.stamp.nanosec)
        # From the first checkpoint the recorder holds on every topic on, each message sim_arm
        # published must be in the bag: number n of `published` means published - n + 1 of them.
        first = max(min(v) for v in stamps.values()) if all(stamps.values()) else None
        mark = next(((n, t) for n, t in marks if first is not None and t >= first), None)
        if mark is None:
            sys.exit(f"bench_load: no checkpoint of sim_arm after the recorder's first message: {marks} vs {first}")
        expected = published - mark[0] + 1
        recorded = {t: sum(1 for x in v if x >= mark[1]) for t, v in stamps.items()}

    lost_reported = {}
    for line in est.lines:
        for n, topic in LOST.findall(line):
            lost_reported[topic] = lost_reported.get(topic, 0) + int(n)
    latencies = [answered[i] - sent[i] for i in sorted(sent)]
    js = sorted(stamps["/wam/joint_states"])
    rate = round((len(js) - 1) / ((js[-1] - js[0]) / 1e9), 1) if len(js) > 1 else 0.0
    quarter = max(1, len(latencies) // 4)
    lost = sum(expected - n for n in recorded.values())
    result = {
        "seconds": round(window, 3),
        "sim_arm_rate_hz": rate,
        "published_per_topic": published,
        "checked_from_message": mark[0],
        "expected_per_topic": expected,
        "recorded": recorded,
        "lost": lost,
        "contacts": len(sent),
        "answered": sum(1 for i in sent if i in answered),
        "contact_to_belief": summary(latencies),
        "first_quarter": summary(latencies[:quarter]),
        "last_quarter": summary(latencies[-quarter:]),
        "queue_depth": depth,
        "held_back": {"contacts": held_back, "seconds": round(held_seconds, 3)},
        "estimator_lost": lost_reported,
        "cpu_percent_of_one_core": cpu,
        "smoke": a.smoke,
    }
    print(json.dumps(result))
    ok = lost == 0 and result["answered"] == len(sent) and not lost_reported and (a.smoke or held_back == 0)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
