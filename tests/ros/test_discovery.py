"""Discovery between rclpy (Fast DDS) and the Rust nodes: regression tests of the races found.

The scenario and the graph a watcher must see come from tests/ros/discovery_stress.py, the
stress script that found them; patches/rustdds/PATCHED.md explains the causes and the fixes.
"""

import discovery_stress as stress

ORDER = ["watcher", *stress.NODES]
# Not a timing bound: before the fix, a node that was missed was never listed, however long the
# watcher waited; with it, the full graph shows within about a second.
DEADLINE = 60.0


def test_regression_a_peer_up_first_lists_every_node_of_three_started_together(
    dds_domain, tmp_path
):
    # An rclpy participant up just before three nodes that start together is the order in which a
    # repaired first SEDP sample reached Fast DDS behind later ones, about one start in five.
    # Five starts (with the rustdds of before the fix, one run of this test in two failed), each
    # on a domain of its own so that no earlier participant can be listed.
    for k in range(5):
        logs = tmp_path / f"start{k}"
        logs.mkdir()
        rec = stress.one_run(
            ORDER, [0.0] * len(ORDER), DEADLINE, "debug", logs, domain=(dds_domain + 20 * k) % 101 + 1
        )
        assert rec["ok"], f"start {k}: {rec}\n" + "\n".join(
            f"--- {f.name}\n{f.read_text()[-3000:]}" for f in sorted(logs.glob("*.log"))
        )
