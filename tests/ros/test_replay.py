"""wrt_replay (nodes/src/bin/wrt_replay.rs) on a bag recorded from the running node set.

The belief_estimator and the bag_recorder run as processes; rclpy plays the vision node and the
executive (an initial estimate, two commands with their contacts, and a contact for an unknown
command that the node refuses). The recorder is stopped with SIGINT, then `wrt_replay` feeds
the bag through the estimator code again: every recorded belief must be reproduced (exit 0) and
the table must list every recorded input, in order.
"""

import os
import re
import signal
import subprocess
import time

from conftest import ROOT
from peer import exe
from test_belief_estimator import (  # noqa: F401  (expected is a fixture)
    DEADLINE,
    Peer,
    command_msg,
    contact_msg,
    estimate_msg,
    expected,
)

TOPICS = [
    "/wrt/initial_estimate",
    "/wrt/trajectory_command",
    "/wrt/contact_observation",
    "/wrt/belief",
]
ROW = re.compile(r"^\s*(\d+)\s+([\d.]+)\s+(\w+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(.*)$")


def replay_cmd():
    path = os.environ.get("WRT_REPLAY")
    if path:
        return [path]
    return ["cargo", "run", "-q", "-p", "wrt_nodes", "--bin", "wrt_replay", "--"]


def start_recorder(domain, bag):
    return subprocess.Popen(
        exe("WRT_BAG_RECORDER", "bag_recorder")
        + ["--output", str(bag), "--topics", ",".join(TOPICS)],
        cwd=ROOT,
        env=dict(os.environ, ROS_DOMAIN_ID=str(domain)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def spin_for(peer, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        peer.ex.spin_once(timeout_sec=0.02)


def test_a_recorded_session_replays_exactly(tmp_path, dds_domain, expected):  # noqa: F811
    bag = tmp_path / "session"
    peer = Peer(dds_domain)
    rec = start_recorder(dds_domain, bag)
    try:
        pubs = [peer.estimate_pub, peer.command_pub, peer.contact_pub]
        # The node and the recorder subscribe to every input; the recorder to the belief too
        # (beside this peer), once discovery shows the node's publisher.
        peer.spin_until(
            lambda: all(p.get_subscription_count() >= 2 for p in pubs)
            and peer.node.count_subscribers("/wrt/belief") >= 2
            and rec.poll() is None,
            "the node's and the recorder's subscriptions",
        )
        pr = expected["prior"]
        joint, sensor = expected["joint"], expected["sensor"]
        peer.estimate_pub.publish(estimate_msg(pr["x"], pr["y"], pr["yaw"], pr["std"]))
        peer.spin_until(lambda: len(peer.beliefs) >= 1, "the prior's belief")

        def step(command_id, script, want):
            peer.command_pub.publish(command_msg(command_id, script))
            # The node reads commands and contacts from two topics in any order: let the
            # command land first, as an executive does by waiting for the arm.
            spin_for(peer, 0.5)
            seen = len(peer.beliefs)
            peer.contact_pub.publish(contact_msg(command_id, script["distance"], joint, sensor))
            peer.spin_until(lambda: len(peer.beliefs) > seen, f"the update of {command_id}")
            assert peer.beliefs[-1].entropy == want["entropy"]

        step(7, expected["command_7"], expected["after_7"])
        peer.contact_pub.publish(contact_msg(999, 0.2, joint, sensor))
        peer.wait_warning("unknown command id 999")
        step(8, expected["command_8"], expected["after_8"])
        spin_for(peer, 1.0)
        rec.send_signal(signal.SIGINT)
        out, err = rec.communicate(timeout=DEADLINE)
        assert rec.returncode == 0, err
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait()
        peer.close()

    got = subprocess.run(
        replay_cmd() + [str(bag), "--params-file", "config/belief_estimator.yaml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert got.returncode == 0, got.stdout + got.stderr
    rows = [m.groups() for m in map(ROW.match, got.stdout.splitlines()) if m]
    kinds = [(r[2], r[3], r[7].split(" ")[0]) for r in rows]
    assert kinds == [
        ("estimate", "-", "ok"),
        ("command", "7", "stored"),
        ("contact", "7", "ok"),
        ("contact", "999", "refused"),
        ("command", "8", "stored"),
        ("contact", "8", "ok"),
    ], got.stdout
    assert [int(r[0]) for r in rows] == list(range(1, len(rows) + 1))
    times = [float(r[1]) for r in rows]
    assert times == sorted(times), "rows are in log-time order"
    for r in rows:
        if r[7] == "ok":
            assert r[4] == r[5] != "-", r  # the same most likely cell
            assert float(r[6]) <= 1e-12, r
    assert "all 3 recorded beliefs reproduced" in got.stdout, got.stdout
