"""Contact -> belief latency with and without SROS2, in the same run.

    .venv/bin/python tests/ros/bench_security.py [--episodes 3] [--debug]

Runs launch-scripts/episode (which isolates itself) alternately unsecured and `--secure`, on the
coarse grids of tests/ros/test_episode.py, each recorded with --record. In each bag, the latency
of a contact is the time from the recorder's receipt of a /wrt/contact_observation to its receipt
of the next /wrt/belief (both at the one recorder, so one clock; the estimator publishes one
belief per contact). Prints p50, p99 and the count per mode, and the episodes' wall times.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml
from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).parent))
from test_episode import CACHE, OBJECT, coarse  # noqa: E402


def params(d):
    grid = {"x": (0.01, 0.02), "y": (0.01, 0.02), "theta": (0.05, 0.1)}
    tables = d / "tables.toml"
    tables.write_text(coarse((ROOT / "config/tables.toml").read_text(), "relative", grid))
    experiment = d / "experiment.toml"
    experiment.write_text(coarse((ROOT / "config/experiment.toml").read_text(), "grid", grid))
    files = {"tables": str(tables), "experiment": str(experiment)}
    models = dict(files, tables_cache=str(CACHE))
    path = d / "coarse.yaml"
    path.write_text(yaml.safe_dump({
        "/**/sim_arm": {"ros__parameters": dict(files)},
        "/**/belief_estimator": {"ros__parameters": dict(models)},
        "/**/wrt_selector": {"ros__parameters": dict(models)},
    }))
    return path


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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--debug", action="store_true")
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="wrt-bench-security-"))
    p = params(work)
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
    for mode, xs in results.items():
        print(f"{mode}: contact -> belief p50 {pct(xs, 50):.1f} ms, p99 {pct(xs, 99):.1f} ms "
              f"({len(xs)} contacts); episode wall time {min(walls[mode]):.1f}..{max(walls[mode]):.1f} s")


if __name__ == "__main__":
    main()
