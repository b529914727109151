"""Contact -> belief latency with and without SROS2, in the same run.

    launch-scripts/isolate -- .venv/bin/python tests/ros/bench_security.py [--episodes 3] [--debug]

Runs launch-scripts/episode (which isolates itself) alternately unsecured and `--secure`, on the
coarse grids of tests/ros/test_episode.py, each recorded with --record. In each bag, the latency
of a contact is the time from the recorder's receipt of a /wrt/contact_observation to its receipt
of the next /wrt/belief (both at the one recorder, so one clock; the estimator publishes one
belief per contact). Prints p50, p99 and the count per mode, and the episodes' wall times.

Then the discovery time, `--starts` times per mode: sim_arm and the belief_estimator started
together (secured: each in its enclave of a keystore made for this domain), until the estimator
logs the prior made from sim_arm's latched /wrt/initial_estimate: both nodes' start-up, the
discovery (and, secured, the authentication handshake and key exchange) and the first sample.
Binaries: $WRT_SIM_ARM and $WRT_BELIEF_ESTIMATOR (as tests/ros/run sets them), else cargo's
target folder. Must run inside a network namespace (launch-scripts/isolate).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).parent))
from conftest import NodeProcess  # noqa: E402
from test_episode import OBJECT, write_coarse_params  # noqa: E402


def latencies(bag):
    (mcap,) = bag.glob("*.mcap")
    events = []
    with open(mcap, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(
                topics=["/wrt/contact_observation", "/wrt/belief"]):
            events.append((message.log_time, channel.topic))
    events.sort()
    out = []
    for i, (t, topic) in enumerate(events):
        if topic == "/wrt/contact_observation":
            nxt = next((u for u, k in events[i + 1:] if k == "/wrt/belief"), None)
            if nxt is not None:
                out.append((nxt - t) / 1e6)
    return out


def pct(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def discovery(starts, work):
    """Seconds from starting sim_arm and the belief_estimator to the estimator's first prior,
    per mode."""
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "debug"
    arm = os.environ.get("WRT_SIM_ARM", str(target / "sim_arm"))
    est = os.environ.get("WRT_BELIEF_ESTIMATOR", str(target / "belief_estimator"))
    ks = work / "keystore"
    subprocess.run([str(ROOT / "launch-scripts/keystore"), ks], cwd=ROOT, check=True,
                   capture_output=True)
    base = dict(os.environ)
    for k in [k for k in base if k.startswith("ROS_SECURITY_")]:
        del base[k]
    secured = dict(base, ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce",
                   ROS_SECURITY_KEYSTORE=str(ks))
    out = {"unsecured": [], "secured": []}
    for _ in range(starts):
        for mode in out:
            env = secured if mode == "secured" else base
            e = (lambda n: ["-e", f"/wrt/{n}"]) if mode == "secured" else (lambda n: [])
            t0 = time.monotonic()
            procs = [
                NodeProcess([arm, "--ros-args", "--params-file", "config/sim_arm.yaml",
                             *e("sim_arm")], env),
                NodeProcess([est, "--ros-args", "--params-file", "config/belief_estimator.yaml",
                             *e("belief_estimator")], env),
            ]
            try:
                procs[1].wait_ready("new prior from /wrt/initial_estimate", 60)
                out[mode].append(time.monotonic() - t0)
            finally:
                for p in procs:
                    p.stop()
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--debug", action="store_true")
    ap.add_argument("--starts", type=int, default=5)
    a = ap.parse_args()
    if not os.environ.get("WRT_NETNS"):
        sys.exit("run inside launch-scripts/isolate: the discovery part starts nodes directly")
    work = Path(tempfile.mkdtemp(prefix="wrt-bench-security-"))
    p = write_coarse_params(work)
    results = {"unsecured": [], "secured": []}
    walls = {"unsecured": [], "secured": []}
    for k in range(a.episodes):
        for mode in ["unsecured", "secured"]:
            run = work / f"{mode}-{k}"
            cmd = [str(ROOT / "launch-scripts/episode"), "--object", OBJECT, "--seed", str(3 + k),
                   "--params-file", str(p), "--record", str(run)]
            if a.debug:
                cmd.append("--debug")
            if mode == "secured":
                cmd.append("--secure")
            t0 = time.monotonic()
            r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True,
                               env=dict(os.environ))
            walls[mode].append(time.monotonic() - t0)
            if not (run / "bag").is_dir():
                sys.exit(f"{mode} episode {k} left no bag:\n{r.stdout}\n{r.stderr}")
            results[mode] += latencies(run / "bag")
            print(f"{mode} episode {k}: {r.stdout.strip().splitlines()[-2:]}", file=sys.stderr)
    found = discovery(a.starts, work)
    for mode, xs in results.items():
        print(f"{mode}: contact -> belief p50 {pct(xs, 50):.1f} ms, p99 {pct(xs, 99):.1f} ms "
              f"({len(xs)} contacts); episode wall time {min(walls[mode]):.1f}..{max(walls[mode]):.1f} s")
    for mode, xs in found.items():
        print(f"{mode}: start to the estimator's first prior: median {pct(xs, 50):.2f} s, "
              f"{min(xs):.2f}..{max(xs):.2f} s ({len(xs)} starts)")


if __name__ == "__main__":
    main()
