#!/usr/bin/env python3
"""Discovery stress: many starts of the three nodes and an rclpy watcher, in random orders.

    discovery_stress.py [--runs 50] [--seed 1] [--deadline 60] [--max-delay 2.0]
                        [--profile debug|release] [--json FILE] [--security]

Each run is a fresh network namespace of its own (launch-scripts/isolate, loopback only) with a
domain id of its own. In it, the watcher (rclpy) and the three nodes (sim_arm, belief_estimator,
wrt_selector) start in a random order (the watcher first, last or in between), with a random
delay of up to --max-delay seconds before each start. The run then measures the time from the
last start until the watcher's graph is complete: every node in `get_node_names_and_namespaces`,
and every one of its topics with its type in `get_publisher_names_and_types_by_node` and
`get_subscriber_names_and_types_by_node`. A run that does not complete within --deadline
seconds fails and names what was missing.

It prints one line per run and a summary (p50, p99 and max of the time to the full graph), writes
the runs as JSON with --json, and exits 1 if any run failed. It is not part of CI (50 runs take
several minutes); `--runs 1` is its smoke mode. Run it as root (it makes the namespaces); it opens
no DDS participant itself outside them.

--security: the time to the full graph secured and unsecured, alternated in one run (rclpy cannot
be the watcher under DDS Security: the wheels' Fast DDS has none). Each run is a pair of starts
in one random order (the same order and delays for both; which mode goes first alternates): all
four nodes (the bag_recorder too) and the watcher, the Rust tool `graph_watcher`
(nodes/examples/graph_watcher.rs, binary $WRT_GRAPH_WATCHER, else cargo's target folder), once
unsecured and once under SROS2 (Enforce, each node in its enclave of a keystore made once by
launch-scripts/keystore, the watcher in /wrt/graph_watcher). The full graph is
`wrt_nodes::graph`'s: every node, and each of its topics (with its type) and services, announced
by that node. The time is from the last start to the watcher's report. It prints one JSON
summary per mode (n, completed, failed, p50_s, p99_s, max_s); `--security --runs 1` is its smoke
mode.

For diagnosis: WRT_DISCOVERY_CAPTURE=1 records each run's RTPS traffic on the namespace's loopback
into its log folder (rtps.pcap, needs tcpdump); WRT_DISCOVERY_WATCHER_ARGS passes arguments to
rclpy.init (e.g. "--ros-args --log-level debug"); RUST_LOG=rustdds=debug makes the nodes log
RustDDS's discovery. A failed run keeps its logs and names what the watcher was missing, with the
endpoints it knew and the ros_discovery_info writers it had matched.
"""

import argparse
import json
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NODES = ("sim_arm", "belief_estimator", "wrt_selector")
ENV_EXE = {
    "sim_arm": "WRT_SIM_ARM",
    "belief_estimator": "WRT_BELIEF_ESTIMATOR",
    "wrt_selector": "WRT_SELECTOR",
    "bag_recorder": "WRT_BAG_RECORDER",
}
# --security: the four nodes and the Rust watcher.
SECURED_NODES = (*NODES, "bag_recorder")
MODES = ("unsecured", "secured")
# The keystore's governance covers one domain; every --security run is in a namespace of its own.
SECURED_DOMAIN = 7

# What a complete graph shows of each node: (published, subscribed) topic -> type.
GRAPH = {
    "sim_arm": (
        {
            "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
            "/wrt/initial_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
            "/wam/joint_states": "sensor_msgs/msg/JointState",
        },
        {"/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand"},
    ),
    "belief_estimator": (
        {"/wrt/belief": "wrt_msgs/msg/Belief"},
        {
            "/wrt/initial_estimate": "geometry_msgs/msg/PoseWithCovarianceStamped",
            "/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand",
            "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
        },
    ),
    "wrt_selector": (
        {
            "/wrt/trajectory_command": "wrt_msgs/msg/TrajectoryCommand",
            "/wrt/execution_status": "wrt_msgs/msg/ExecutionStatus",
        },
        {
            "/wrt/belief": "wrt_msgs/msg/Belief",
            "/wrt/contact_observation": "wrt_msgs/msg/ContactObservation",
        },
    ),
}


def missing_from_graph(node):
    """What the watcher's graph still lacks: node names, or 'node: pub/sub topic type'."""
    listed = set(map(tuple, node.get_node_names_and_namespaces()))
    missing = []
    for name, (pubs, subs) in GRAPH.items():
        if (name, "/") not in listed:
            missing.append(f"node {name}")
            continue
        for kind, want, found in (
            ("pub", pubs, node.get_publisher_names_and_types_by_node(name, "/")),
            ("sub", subs, node.get_subscriber_names_and_types_by_node(name, "/")),
        ):
            got = {topic: types for topic, types in found}
            missing += [
                f"{name}: {kind} {topic} {t}" for topic, t in want.items() if t not in got.get(topic, [])
            ]
    return missing


def endpoints_seen(node):
    """For a failed run: the endpoints the watcher knows per topic (from SEDP) and the node each
    belongs to (from ros_discovery_info; `_NODE_NAME_UNKNOWN_` when that has not arrived)."""
    topics = sorted({t for pubs, subs in GRAPH.values() for t in (*pubs, *subs)})
    seen = {}
    for topic in topics:
        seen[topic] = {
            "pub": sorted(i.node_name for i in node.get_publishers_info_by_topic(topic)),
            "sub": sorted(i.node_name for i in node.get_subscriptions_info_by_topic(topic)),
        }
    seen["ros_discovery_info (DDS writers)"] = sorted(
        "".join(f"{b:02x}" for b in i.endpoint_gid[:12])
        for i in node.get_publishers_info_by_topic("ros_discovery_info", no_mangle=True)
    )
    return seen


def executable(name, profile):
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if name == "graph_watcher":
        return os.environ.get("WRT_GRAPH_WATCHER") or str(target / profile / "examples" / name)
    return os.environ.get(ENV_EXE[name]) or str(target / profile / name)


def node_command(who, profile, logs, secured):
    """The command line of node `who` (or of the Rust watcher) for a --security start."""
    if who == "graph_watcher":
        cmd = [executable(who, profile), str(secured["deadline"]), "--ros-args"]
    elif who == "bag_recorder":
        cmd = [executable(who, profile), "--output", str(Path(logs) / "bag"), "--ros-args",
               "--params-file", "config/bag_recorder.yaml"]
    else:
        params = "config/wrt_selector.yaml" if who == "wrt_selector" else f"config/{who}.yaml"
        cmd = [executable(who, profile), "--ros-args", "--params-file", params]
        if who != "sim_arm":
            cmd += ["-p", "model:=probe"]
    if secured.get("keystore"):
        cmd += ["-e", f"/wrt/{who}"]
    return cmd


def secured_env(env, keystore):
    """`env` without ROS_SECURITY_*, then with SROS2 on (Enforce) over `keystore` if given."""
    env = {k: v for k, v in env.items() if not k.startswith("ROS_SECURITY_")}
    if keystore:
        env |= {"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": "Enforce",
                "ROS_SECURITY_KEYSTORE": str(keystore)}
    return env


def stop_all(procs):
    """SIGINT to each process still running, then a wait for each (a kill after 20 s)."""
    procs = list(procs)
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def one_graph_run(order, delays, deadline, profile, logs, keystore=None, domain=None,
                  commands=None, then=None):
    """One --security start inside the current (isolated) namespace: the nodes and the Rust
    watcher in `order`, each after its delay, secured over `keystore` when given, on `domain`
    (default: ROS_DOMAIN_ID). `commands` may replace a node's command line (a test starts one
    with another keystore). `then`, if given, is waited for (up to `deadline` s, every 0.1 s)
    once the watcher has reported and before the nodes stop: a test's condition on the nodes'
    logs. Returns its record: ok, seconds from the last start to the watcher's report, what the
    watcher still missed, and whether `then` held."""
    import threading

    if not os.environ.get("WRT_NETNS"):
        sys.exit("discovery_stress: a start must run inside launch-scripts/isolate")
    domain = int(os.environ["ROS_DOMAIN_ID"]) if domain is None else domain
    env = secured_env(dict(os.environ, ROS_DOMAIN_ID=str(domain)), keystore)
    procs = {}
    report = {}
    started = {}
    t_start = time.monotonic()

    def read_watcher(out):
        for line in out:
            if line.startswith("{") and "t" not in report:
                t = time.monotonic()
                report["line"] = json.loads(line)
                # "t" last: the waiting loop takes it as the whole report being there (set
                # first, it once let the loop read no line: "the watcher reported nothing").
                report["t"] = t

    try:
        for who, delay in zip(order, delays):
            time.sleep(delay)
            started[who] = time.monotonic() - t_start
            cmd = (commands or {}).get(who) or node_command(
                who, profile, logs, {"deadline": deadline, "keystore": keystore})
            with open(Path(logs) / f"{who}.log", "w") as log:
                procs[who] = subprocess.Popen(
                    cmd, cwd=ROOT, env=env,
                    stdout=subprocess.PIPE if who == "graph_watcher" else log,
                    stderr=log if who == "graph_watcher" else subprocess.STDOUT,
                    text=True,
                )
            if who == "graph_watcher":
                reader = threading.Thread(target=read_watcher, args=(procs[who].stdout,),
                                          daemon=True)
                reader.start()
        t_last = time.monotonic()
        missing = []
        while "t" not in report:
            for name, p in procs.items():
                if p.poll() is not None and name != "graph_watcher":
                    missing = [f"{name} exited with {p.returncode}"]
            if missing:
                break
            if procs["graph_watcher"].poll() is not None:
                reader.join(timeout=5)
                if "t" not in report:
                    missing = [f"graph_watcher exited with {procs['graph_watcher'].returncode}"]
                break
            time.sleep(0.01)
        line = report.get("line", {})
        ok = not missing and line.get("full_graph") is True
        then_held = None
        if then is not None:
            end = time.monotonic() + deadline
            while not (then_held := then()) and time.monotonic() < end:
                time.sleep(0.1)
        if not missing and not ok:
            missing = line.get("missing", ["the watcher reported nothing"])
        return {
            "ok": ok,
            "secured": bool(keystore),
            "seconds": round(report["t"] - t_last, 3) if ok else None,
            "watcher_seconds": line.get("seconds"),
            "order": list(order),
            "delays": [round(d, 3) for d in delays],
            "started": {k: round(v, 3) for k, v in started.items()},
            "missing": missing,
            "then": then_held,
        }
    finally:
        stop_all(procs.values())


def one_run(order, delays, deadline, profile, logs, domain=None):
    """One run inside the current (isolated) namespace, on `domain` (default: ROS_DOMAIN_ID);
    returns its record."""
    if not os.environ.get("WRT_NETNS"):
        sys.exit("discovery_stress: --one must run inside launch-scripts/isolate")
    domain = int(os.environ["ROS_DOMAIN_ID"]) if domain is None else domain
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    procs = {}
    watcher = None
    ctx = None
    started = {}
    t_start = time.monotonic()
    capture = None
    if os.environ.get("WRT_DISCOVERY_CAPTURE"):
        # Diagnosis only: the RTPS traffic of this run on the namespace's loopback.
        capture = subprocess.Popen(
            ["tcpdump", "-i", "lo", "-U", "-s", "0", "-w", str(Path(logs) / "rtps.pcap"), "udp"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        time.sleep(0.5)
    try:
        for who, delay in zip(order, delays):
            time.sleep(delay)
            started[who] = time.monotonic() - t_start
            if who == "watcher":
                import rclpy  # imported here: rclpy opens nothing before init

                ctx = rclpy.Context()
                rclpy.init(context=ctx, domain_id=domain,
                           args=os.environ.get("WRT_DISCOVERY_WATCHER_ARGS", "").split() or None)
                watcher = rclpy.create_node("discovery_watcher", context=ctx)
            else:
                params = "config/wrt_selector.yaml" if who == "wrt_selector" else f"config/{who}.yaml"
                args = ["--ros-args", "--params-file", params]
                if who != "sim_arm":
                    args += ["-p", "model:=probe"]
                with open(Path(logs) / f"{who}.log", "w") as log:
                    procs[who] = subprocess.Popen(
                        [executable(who, profile), *args],
                        cwd=ROOT,
                        env=env,
                        stdout=log,
                        stderr=subprocess.STDOUT,
                    )
        from rclpy.executors import SingleThreadedExecutor

        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(watcher)
        t_last = time.monotonic()
        missing = missing_from_graph(watcher)
        while missing and time.monotonic() - t_last < deadline:
            ex.spin_once(timeout_sec=0.02)
            for name, p in procs.items():
                if p.poll() is not None:
                    missing = [f"{name} exited with {p.returncode}"]
                    break
            else:
                missing = missing_from_graph(watcher)
                continue
            break
        elapsed = time.monotonic() - t_last
        rec = {
            "ok": not missing,
            "seconds": round(elapsed, 3),
            "order": list(order),
            "delays": [round(d, 3) for d in delays],
            "started": {k: round(v, 3) for k, v in started.items()},
            "missing": missing,
        }
        if missing:
            rec["endpoints"] = endpoints_seen(watcher)
        return rec
    finally:
        stop_all(procs.values())
        if capture is not None:
            capture.send_signal(signal.SIGINT)
            capture.wait(timeout=10)
        if watcher is not None:
            watcher.destroy_node()
            import rclpy

            rclpy.shutdown(context=ctx)


def percentile(xs, q):
    xs = sorted(xs)
    k = min(len(xs) - 1, max(0, round(q / 100 * (len(xs) - 1))))
    return xs[k]


def summary_of(runs):
    done = [r["seconds"] for r in runs if r["ok"]]
    out = {"n": len(runs), "completed": len(done), "failed": len(runs) - len(done)}
    if done:
        out |= {
            "p50_s": round(statistics.median(done), 3),
            "p99_s": round(percentile(done, 99), 3),
            "max_s": round(max(done), 3),
        }
    if done and out["failed"]:
        out["note"] = (f"p50, p99 and max of the completed runs only: {out['failed']} did not "
                       "complete within the deadline")
    return out


def order_error(a, names):
    """Why --order is not `names` in some order, or None."""
    if a.order and sorted(a.order.split(",")) != sorted(names):
        return f"--order must name each of {', '.join(names)} once"
    return None


def start_plan(rng, names, a):
    """The order to start `names` in (random, or --order's) and a random delay before each.

    The shuffle is drawn even under --order, so that a seed gives the same delays either way."""
    order = list(names)
    rng.shuffle(order)
    if a.order:
        order = a.order.split(",")
    return order, [rng.uniform(0.0, a.max_delay) for _ in order]


def security(a):
    """--security: pairs of starts, unsecured and secured, in one random order each."""
    names = ("graph_watcher",) + SECURED_NODES
    if bad := order_error(a, names):
        sys.exit(bad)
    rng = random.Random(a.seed)
    work = Path(tempfile.mkdtemp(prefix="wrt-discovery-security-"))
    keystore = work / "keystore"
    subprocess.run([str(ROOT / "launch-scripts/keystore"), "--domain", str(SECURED_DOMAIN),
                    keystore], cwd=ROOT, check=True, capture_output=True)
    runs = []
    for i in range(a.runs):
        order, delays = start_plan(rng, names, a)
        modes = MODES if i % 2 == 0 else MODES[::-1]
        for mode in modes:
            logs = work / f"{i}-{mode}"
            logs.mkdir()
            plan = {"order": order, "delays": delays, "logs": str(logs),
                    "keystore": str(keystore) if mode == "secured" else None}
            out = subprocess.run(
                [str(ROOT / "launch-scripts/isolate"), "--domain", str(SECURED_DOMAIN), "--",
                 sys.executable, __file__, "--one", json.dumps(plan), "--deadline",
                 str(a.deadline), "--profile", a.profile],
                capture_output=True, text=True,
                timeout=a.deadline + 60 + a.max_delay * len(order),
            )
            (logs / "stress.log").write_text(out.stderr)
            try:
                rec = json.loads(out.stdout.strip().splitlines()[-1])
            except (IndexError, json.JSONDecodeError):
                rec = {"ok": False, "seconds": None, "order": order,
                       "missing": [out.stderr[-2000:]]}
            rec |= {"run": i, "mode": mode, "logs": str(logs)}
            runs.append(rec)
            where = " ".join(order)
            if rec["ok"]:
                print(f"run {i:3} {mode:9}: full graph {rec['seconds']:6.2f} s after the last "
                      f"start ({where})")
            else:
                print(f"run {i:3} {mode:9}: FAILED ({where}): missing {rec['missing']}; "
                      f"logs in {logs}")
            sys.stdout.flush()
    summary = {mode: summary_of([r for r in runs if r["mode"] == mode]) for mode in MODES}
    print(json.dumps(summary))
    if a.json:
        Path(a.json).write_text(json.dumps({"summary": summary, "runs": runs}, indent=1))
    return 1 if any(s["failed"] for s in summary.values()) else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--deadline", type=float, default=60.0, help="seconds per run")
    ap.add_argument("--max-delay", type=float, default=2.0, help="seconds before each start")
    ap.add_argument("--profile", choices=["debug", "release"], default="debug")
    ap.add_argument("--order", help="a fixed start order instead of random ones, e.g. "
                    "watcher,sim_arm,belief_estimator,wrt_selector")
    ap.add_argument("--json", help="write every run's record to this file")
    ap.add_argument("--security", action="store_true",
                    help="the four nodes and the Rust watcher, secured and unsecured alternated")
    ap.add_argument("--one", help=argparse.SUPPRESS)  # internal: JSON of one run's plan
    a = ap.parse_args()

    if a.one:
        plan = json.loads(a.one)
        if "keystore" in plan:
            rec = one_graph_run(plan["order"], plan["delays"], a.deadline, a.profile,
                                plan["logs"], keystore=plan["keystore"])
        else:
            rec = one_run(plan["order"], plan["delays"], a.deadline, a.profile, plan["logs"])
        print(json.dumps(rec))
        return 0
    if a.security:
        return security(a)

    if a.runs < 1:
        ap.error("--runs must be at least 1")
    names = ("watcher",) + NODES
    if bad := order_error(a, names):
        ap.error(bad)
    rng = random.Random(a.seed)
    python = sys.executable
    runs = []
    for i in range(a.runs):
        order, delays = start_plan(rng, names, a)
        logs = tempfile.mkdtemp(prefix=f"wrt-discovery-{i}-")
        plan = json.dumps({"order": order, "delays": delays, "logs": logs})
        domain = i % 101 + 1
        out = subprocess.run(
            [
                str(ROOT / "launch-scripts/isolate"), "--domain", str(domain), "--",
                python, __file__, "--one", plan, "--deadline", str(a.deadline),
                "--profile", a.profile,
            ],
            capture_output=True,
            text=True,
            timeout=a.deadline + 60 + a.max_delay * len(order),
        )
        Path(logs, "watcher.log").write_text(out.stderr)
        try:
            rec = json.loads(out.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            rec = {"ok": False, "seconds": None, "order": order, "missing": [out.stderr[-2000:]]}
        rec["run"] = i
        rec["domain"] = domain
        rec["logs"] = logs
        runs.append(rec)
        where = " ".join(rec["order"])
        if rec["ok"]:
            print(f"run {i:3}: full graph {rec['seconds']:6.2f} s after the last start ({where})")
        else:
            print(f"run {i:3}: FAILED ({where}): missing {rec['missing']}; logs in {logs}")
            if rec.get("endpoints"):
                print(f"         endpoints the watcher knows: {json.dumps(rec['endpoints'])}")
        sys.stdout.flush()

    done = [r["seconds"] for r in runs if r["ok"]]
    failed = len(runs) - len(done)
    summary = {"runs": len(runs), "completed": len(done), "failed": failed}
    if done:
        summary |= {
            "p50_s": round(statistics.median(done), 3),
            "p99_s": round(percentile(done, 99), 3),
            "max_s": round(max(done), 3),
        }
    print(json.dumps(summary))
    if a.json:
        Path(a.json).write_text(json.dumps({"summary": summary, "runs": runs}, indent=1))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
