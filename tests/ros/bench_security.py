"""Contact -> belief latency with and without SROS2, in the same run; and the discovery time.

    launch-scripts/isolate -- .venv/bin/python tests/ros/bench_security.py \
        [--rounds 4] [--contacts 100] [--hz 25] [--starts 5] [--profile debug] [--smoke]

The latency, `--rounds` times unsecured then secured (alternated in one run), each time with a
fresh belief_estimator on the probe backend (config/belief_estimator.yaml; secured: in its
enclave of a keystore made for this domain) fed by `command_publisher --stream`
(nodes/examples/command_publisher.rs): its contact source is a participant in /wrt/sim_arm's
enclave (the initial estimate, the contacts), its executive one in /wrt/wrt_selector's (the
commands, the /wrt/belief reader); rclpy's Fast DDS has no security, so it cannot be the source.
The input is tests/ros/bench_estimator_latency.py's (its prior, commands and contacts, the
readings alternating, a fresh prior every --batch), `--warmup` + `--contacts` contacts per round
and mode at `--hz`. A latency is from just before a contact's publication to the receipt of the
belief of its command id, both in the one command_publisher process (one clock); the first
`--warmup` of each round are not counted (they may pay for the last of discovery's handshakes).

Then the discovery time, `--starts` times per mode: sim_arm and the belief_estimator started
together (secured: each in its enclave of a keystore made for this domain), until the estimator
logs the prior made from sim_arm's latched /wrt/initial_estimate: both nodes' start-up, the
discovery (and, secured, the authentication handshake and key exchange) and the first sample.

Binaries: $WRT_BELIEF_ESTIMATOR, $WRT_SIM_ARM and $WRT_COMMAND_PUBLISHER (as tests/ros/run sets
them), else cargo's target folder for --profile. Prints one JSON object on stdout (p50, p99 and n
per mode, nearest rank) and a readable summary on stderr; exits 1 if a node or the stream fails.
`--smoke` (for launch-scripts/smoke: it checks that the bench runs, not how fast) is
`--rounds 1 --contacts 4 --batch 2 --warmup 0 --starts 1`. Must run inside a network namespace
(launch-scripts/isolate).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).parent))
from bench_estimator_latency import (  # noqa: E402
    READINGS,
    command_msg,
    contact_msg,
    estimate_msg,
    summary,
)
from conftest import NodeProcess  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from test_episode import coarse  # noqa: E402

MODES = ["unsecured", "secured"]
# The demo scenario's grid made coarse (11 x 11 x 11 cells), for --grid coarse: a belief under
# the datagram budget, one DATA in both modes (the full grid's, about 420 kB, goes in DATA_FRAGs,
# which secured RustDDS refused until patches/rustdds's ninth change; docs/security.md).
COARSE_GRID = {"x": (0.02, 0.10), "y": (0.02, 0.10), "theta": (0.10472, 0.5236)}


def keystore_and_envs(work):
    """A keystore for this bench (launch-scripts/keystore, idempotent) and the environment of
    each mode: the caller's without ROS_SECURITY_*, and that with Enforce on the keystore."""
    ks = work / "keystore"
    subprocess.run([str(ROOT / "launch-scripts/keystore"), ks], cwd=ROOT, check=True,
                   capture_output=True)
    base = dict(os.environ)
    for k in [k for k in base if k.startswith("ROS_SECURITY_")]:
        del base[k]
    secured = dict(base, ROS_SECURITY_ENABLE="true", ROS_SECURITY_STRATEGY="Enforce",
                   ROS_SECURITY_KEYSTORE=str(ks))
    return {"unsecured": base, "secured": secured}


def write_stream(path, count, batch):
    """bench_estimator_latency's input as command_publisher --stream reads it (the arm_contacts
    example's layout): its initial estimate, then `count` (command, contact) pairs in batches."""
    hexed = lambda m: serialize_message(m).hex()  # noqa: E731
    ids = list(range(1, count + 1))
    batches = [ids[i:i + batch] for i in range(0, count, batch)]
    path.write_text(json.dumps({
        "estimate": hexed(estimate_msg()),
        "batches": [{"pairs": [{"command": hexed(command_msg(i, READINGS[i % 2][0])),
                                "contact": hexed(contact_msg(i, READINGS[i % 2][1]))}
                               for i in b]} for b in batches],
    }))


def coarse_scenario(d):
    """config/demo.toml on COARSE_GRID, written in folder `d`; returns its path (the
    estimator's `probe_scenario`)."""
    path = d / "demo_coarse.toml"
    path.write_text(coarse((ROOT / "config/demo.toml").read_text(), "grid", COARSE_GRID))
    return path


def contact_latency(a, work, envs):
    """Milliseconds from a contact to its belief, per mode, `a.rounds` rounds alternated."""
    est = os.environ["WRT_BELIEF_ESTIMATOR"]
    pub = os.environ["WRT_COMMAND_PUBLISHER"]
    stream = work / "stream.json"
    write_stream(stream, a.warmup + a.contacts, a.batch)
    scenario = coarse_scenario(work) if a.grid == "coarse" else ROOT / "config/demo.toml"
    out = {m: [] for m in MODES}
    for k in range(a.rounds):
        for mode in MODES:
            e = (lambda n: ["-e", f"/wrt/{n}"]) if mode == "secured" else (lambda n: [])
            node = NodeProcess([est, "--ros-args", "--params-file", "config/belief_estimator.yaml",
                                "-p", f"probe_scenario:={scenario}", *e("belief_estimator")],
                               envs[mode])
            try:
                node.wait_ready(" up: ", 120)
                r = subprocess.run([pub, "--stream", str(stream), "--hz", str(a.hz), "--ros-args",
                                    *e("sim_arm")], cwd=ROOT, env=envs[mode], capture_output=True,
                                   text=True, timeout=600)
                if r.returncode != 0:
                    sys.exit(f"bench_security: {mode} round {k}: command_publisher --stream exited "
                             f"{r.returncode}:\n{r.stderr}\nestimator log:\n{node.log()}")
            except (RuntimeError, subprocess.TimeoutExpired) as err:
                sys.exit(f"bench_security: {mode} round {k}: {err}")
            finally:
                node.stop()
            ms = json.loads(r.stdout)["contact_to_belief_ms"]
            out[mode] += ms[a.warmup:]
            print(f"{mode} round {k}: {len(ms)} contacts, the slowest {max(ms):.1f} ms",
                  file=sys.stderr)
    return out


def pct(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def discovery(starts, work):
    """Seconds from starting sim_arm and the belief_estimator to the estimator's first prior,
    per mode."""
    arm = os.environ["WRT_SIM_ARM"]
    est = os.environ["WRT_BELIEF_ESTIMATOR"]
    envs = keystore_and_envs(work)
    out = {"unsecured": [], "secured": []}
    for _ in range(starts):
        for mode in out:
            env = envs[mode]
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
    ap.add_argument("--rounds", type=int, default=4, help="unsecured-then-secured rounds")
    ap.add_argument("--contacts", type=int, default=100, help="contacts timed per round and mode")
    ap.add_argument("--hz", type=float, default=25.0, help="contacts per second")
    ap.add_argument("--batch", type=int, default=50, help="contacts per prior")
    ap.add_argument("--warmup", type=int, default=5, help="contacts not counted, first of a round")
    ap.add_argument("--starts", type=int, default=5, help="discovery: starts per mode")
    ap.add_argument("--profile", choices=["debug", "release"], default="debug",
                    help="cargo's target folder for binaries not given in the environment")
    ap.add_argument("--grid", choices=["full", "coarse"], default="full",
                    help="the demo scenario's grid as shipped, or COARSE_GRID")
    ap.add_argument("--smoke", action="store_true",
                    help="--rounds 1 --contacts 4 --batch 2 --warmup 0 --starts 1")
    a = ap.parse_args()
    if a.smoke:
        a.rounds, a.contacts, a.batch, a.warmup, a.starts = 1, 4, 2, 0, 1
    if not os.environ.get("WRT_NETNS"):
        sys.exit("run inside launch-scripts/isolate: the bench starts nodes directly")
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / a.profile
    for var, path in [("WRT_BELIEF_ESTIMATOR", "belief_estimator"), ("WRT_SIM_ARM", "sim_arm"),
                      ("WRT_COMMAND_PUBLISHER", "examples/command_publisher")]:
        os.environ.setdefault(var, str(target / path))
    work = Path(tempfile.mkdtemp(prefix="wrt-bench-security-"))
    latency = contact_latency(a, work, keystore_and_envs(work))
    found = discovery(a.starts, work)
    result = {
        "contact_to_belief": {m: summary([x / 1e3 for x in xs]) for m, xs in latency.items()},
        "start_to_first_sample_s": {m: {"median": round(pct(xs, 50), 3), "min": round(min(xs), 3),
                                        "max": round(max(xs), 3), "n": len(xs)}
                                    for m, xs in found.items()},
        "hz": a.hz, "rounds": a.rounds, "warmup_per_round": a.warmup, "batch": a.batch,
        "smoke": a.smoke, "estimator_binary": os.environ["WRT_BELIEF_ESTIMATOR"],
    }
    for mode, s in result["contact_to_belief"].items():
        print(f"{mode}: contact -> belief p50 {s['p50_ms']:.1f} ms, p99 {s['p99_ms']:.1f} ms "
              f"({s['n']} contacts at {a.hz:g} Hz)", file=sys.stderr)
    for mode, xs in found.items():
        print(f"{mode}: start to the estimator's first prior: median {pct(xs, 50):.2f} s, "
              f"{min(xs):.2f}..{max(xs):.2f} s ({len(xs)} starts)", file=sys.stderr)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
