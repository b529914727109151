#!/usr/bin/env python3
"""How long a ROS 2 tool that is already up waits for a Rust node that starts after it.

    discovery_latency.py [--runs 4] [--profile debug|release] [--json FILE]

Each run is a fresh network namespace of its own (launch-scripts/isolate, loopback only). In it,
an rclpy node subscribes to `/wam/joint_states` with `qos_profile_sensor_data` and makes a client
of `/sim_arm/list_parameters`; two seconds later `sim_arm` starts. Measured from the start of the
sim_arm process: when the service is ready at rclpy, when the first joint state arrives, and when
the first reply to a `list_parameters` call arrives. Prints one line per run and a JSON summary
(medians and maxima); exits 1 if a run saw nothing within --deadline seconds. `--runs 1` is its
smoke mode. Run it as root (it makes the namespaces).
"""

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
KEYS = ("service_ready_s", "first_joint_state_s", "first_reply_s")


def one_run(profile, deadline):
    if not os.environ.get("WRT_NETNS"):
        sys.exit("discovery_latency: --one must run inside launch-scripts/isolate")
    import rclpy
    from rcl_interfaces.srv import ListParameters
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import JointState

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("discovery_latency", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    got = []
    node.create_subscription(
        JointState, "/wam/joint_states", lambda _m: got.append(time.monotonic()),
        qos_profile_sensor_data,
    )
    client = node.create_client(ListParameters, "/sim_arm/list_parameters")
    settle = time.monotonic() + 2.0
    while time.monotonic() < settle:
        ex.spin_once(timeout_sec=0.01)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = os.environ.get("WRT_SIM_ARM") or str(target / profile / "sim_arm")
    t0 = time.monotonic()
    arm = subprocess.Popen(
        [exe, "--ros-args", "--params-file", "config/sim_arm.yaml"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    rec, future = {}, None
    try:
        while time.monotonic() - t0 < deadline and len(rec) < len(KEYS):
            ex.spin_once(timeout_sec=0.002)
            now = time.monotonic()
            if got and "first_joint_state_s" not in rec:
                rec["first_joint_state_s"] = round(got[0] - t0, 3)
            if future is None and client.service_is_ready():
                rec["service_ready_s"] = round(now - t0, 3)
                future = client.call_async(ListParameters.Request())
            if future is not None and future.done() and "first_reply_s" not in rec:
                rec["first_reply_s"] = round(now - t0, 3)
    finally:
        arm.send_signal(signal.SIGINT)
        arm.wait(timeout=20)
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    rec["ok"] = len(rec) == len(KEYS)
    return rec


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--deadline", type=float, default=20.0, help="seconds per run")
    ap.add_argument("--profile", choices=["debug", "release"], default="debug")
    ap.add_argument("--json", help="write the runs and the summary to this file")
    ap.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(one_run(a.profile, a.deadline)))
        return 0
    if a.runs < 1:
        ap.error("--runs must be at least 1")
    runs = []
    for i in range(a.runs):
        out = subprocess.run(
            [str(ROOT / "launch-scripts/isolate"), "--domain", str(i % 101 + 1), "--",
             sys.executable, __file__, "--one", "--profile", a.profile,
             "--deadline", str(a.deadline)],
            capture_output=True, text=True, timeout=a.deadline + 60,
        )
        try:
            rec = json.loads(out.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            rec = {"ok": False, "error": out.stderr[-2000:]}
        runs.append(rec)
        print(f"run {i}: " + ", ".join(f"{k} {rec.get(k)}" for k in KEYS))
        sys.stdout.flush()
    summary = {"runs": len(runs), "failed": sum(not r["ok"] for r in runs)}
    for k in KEYS:
        xs = [r[k] for r in runs if k in r]
        if xs:
            name = k.removesuffix("_s")
            summary[f"{name}_p50_s"] = round(statistics.median(xs), 3)
            summary[f"{name}_max_s"] = round(max(xs), 3)
    print(json.dumps(summary))
    if a.json:
        Path(a.json).write_text(json.dumps({"summary": summary, "runs": runs}, indent=1))
    return 1 if summary["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
