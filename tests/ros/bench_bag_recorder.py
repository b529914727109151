"""Sustained recording rate of the bag recorder: JointState at 500 Hz plus the node set's traffic.

Not a pytest test (the file name keeps pytest away): a benchmark that needs DDS, so it runs inside
launch-scripts/isolate with the test venv:

    launch-scripts/isolate -- .venv/bin/python tests/ros/bench_bag_recorder.py \
        [--recorder target/release/bag_recorder] [--seconds 10] [--scale 1] [--smoke]

rclpy publishes on a wall-clock schedule for --seconds, then the recorder is stopped with SIGINT
and the bag read back with rosbags. Prints one JSON object on stdout: published vs recorded
counts per topic, messages per second and MB/s of recorded CDR; exits 1 if any message was lost.
`--smoke` (for CI: it checks that the bench runs, not how fast) is `--seconds 1`.

The rclpy participant starts only once the recorder has logged that it is writing (the order
that avoids the discovery race of issue 12).
"""

import argparse
import copy
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rclpy  # noqa: E402
from conftest import ROOT, NodeProcess  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from test_cdr import examples  # noqa: E402
from wrt_msgs.msg import Belief, ContactObservation, ExecutionStatus  # noqa: E402

# (topic, Hz, example key or class): JointState at 500 Hz, the rest at node-set rates.
TRAFFIC = [
    ("/wam/joint_states", 500, "sensor_msgs/msg/JointState"),
    ("/bhand/joint_states", 100, "sensor_msgs/msg/JointState"),
    ("/wam/pose", 100, "geometry_msgs/msg/PoseWithCovarianceStamped"),
    ("/wrt/belief", 10, "wrt_msgs/msg/Belief"),
    ("/wrt/pose_estimate", 10, "geometry_msgs/msg/PoseWithCovarianceStamped"),
    ("/wrt/contact_observation", 5, "wrt_msgs/msg/ContactObservation"),
    ("/wrt/execution_status", 5, "wrt_msgs/msg/ExecutionStatus"),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--recorder", default=None)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--scale", type=float, default=1.0, help="multiply every rate")
    ap.add_argument("--smoke", action="store_true", help="--seconds 1")
    a = ap.parse_args()
    if a.smoke:
        a.seconds = 1.0
    if not os.environ.get("WRT_NETNS"):
        sys.exit("run inside launch-scripts/isolate (WRT_NETNS unset): refusing to open DDS")
    recorder = a.recorder or str(ROOT / "target/release/bag_recorder")
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    ex = examples()
    values = {t: ex[k] for t, _, k in TRAFFIC}
    values["/wrt/execution_status"] = ex["wrt_msgs/msg/ExecutionStatus"]
    assert isinstance(values["/wrt/belief"], Belief)
    assert isinstance(values["/wrt/contact_observation"], ContactObservation)
    assert isinstance(values["/wrt/execution_status"], ExecutionStatus)

    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bench"
        rec = NodeProcess(
            [recorder, "--output", str(bag), "--topics", ",".join(t for t, _, _ in TRAFFIC)],
            env=dict(os.environ, ROS_DOMAIN_ID=str(domain)),
        )
        try:
            rec.wait_ready("writing ", 30)
        except RuntimeError as e:
            rec.stop()
            sys.exit(f"bench_bag_recorder: {e}")
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=domain)
        node = rclpy.create_node("bag_bench", context=ctx)
        exe = SingleThreadedExecutor(context=ctx)
        exe.add_node(node)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        pubs = {t: node.create_publisher(type(values[t]), t, qos) for t, _, _ in TRAFFIC}
        deadline = time.monotonic() + 30
        while not all(p.get_subscription_count() > 0 for p in pubs.values()):
            exe.spin_once(timeout_sec=0.05)
            if time.monotonic() > deadline or rec.proc.poll() is not None:
                rec.stop()
                sys.exit(f"bench_bag_recorder: the recorder did not subscribe:\n{rec.log()}")
        sent = {t: 0 for t, _, _ in TRAFFIC}
        t0 = time.monotonic()
        next_at = {t: t0 for t, _, _ in TRAFFIC}
        period = {t: 1.0 / (hz * a.scale) for t, hz, _ in TRAFFIC}
        while (now := time.monotonic()) < t0 + a.seconds:
            for t in pubs:
                while next_at[t] <= now:
                    msg = copy.copy(values[t])
                    pubs[t].publish(msg)
                    sent[t] += 1
                    next_at[t] += period[t]
            time.sleep(max(0.0, min(next_at.values()) - time.monotonic()))
        elapsed = time.monotonic() - t0
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            exe.spin_once(timeout_sec=0.05)
        code = rec.stop(timeout=30)
        exe.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        if code != 0:
            sys.exit(f"bench_bag_recorder: the recorder failed ({code}):\n{rec.log()}")
        recorded = {}
        nbytes = 0
        with AnyReader([bag]) as reader:
            for c in reader.connections:
                recorded[c.topic] = c.msgcount
            for _, _, raw in reader.messages():
                nbytes += len(raw)
        mcap_size = sum(p.stat().st_size for p in bag.glob("*.mcap"))

    total_sent = sum(sent.values())
    total_rec = sum(recorded.values())
    result = {
        "seconds": round(elapsed, 3),
        "published": sent,
        "recorded": recorded,
        "lost": total_sent - total_rec,
        "messages_per_second": round(total_rec / elapsed, 1),
        "cdr_MB_per_second": round(nbytes / elapsed / 1e6, 4),
        "mcap_bytes": mcap_size,
        "smoke": a.smoke,
    }
    print(json.dumps(result, indent=2))
    sys.exit(0 if total_sent == total_rec else 1)


if __name__ == "__main__":
    main()
