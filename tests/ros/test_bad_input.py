"""Bad input on the wire, sent from rclpy to the running nodes (docs/limits.md).

For each bad message the test asserts three things: a /rosout warning naming the topic and the
field, the state unchanged (no belief changes, no motion, no answer; the next good message gives
exactly the library's numbers from the state as it was), and the node still alive (its process
runs and it answers the good message). One test per node sends all its bad cases in sequence, so
a node starts once.

The oversized cases are 10^6-element arrays (an 8 MB sample) and 10^6-byte strings: Fast DDS
fragments them, RustDDS reassembles them (it bounds neither a sample's size nor a string's), and
the node refuses them after decoding, by its max_array_length and max_string_length.
"""


import pytest
from peer import expectation
from test_belief_estimator import Peer as EstimatorPeer
from test_belief_estimator import (
    assert_state,
    command_msg,
    contact_msg,
    estimate_msg,
    outputs_caught_up,
    send_step,
)
from test_sim_arm import ARGS as ARM_ARGS
from test_sim_arm import Peer as ArmPeer
from test_sim_arm import command_msg as arm_command_msg
from test_selector import LATCHED as SELECTOR_LATCHED
from test_selector import SCENARIO, TRUE_POSE, Graph, point_belief

import probe_world
from wrt_msgs.msg import Belief

MILLION = 1_000_000


def library(var, name, args=()):
    """What the library computes for the same input (the nodes' `*_expect` examples)."""
    return expectation(var, name, args)


@pytest.fixture(scope="module")
def expected():
    return library("WRT_ESTIMATOR_EXPECT", "estimator_expect")


@pytest.fixture(scope="module")
def arm_expected():
    return library("WRT_SIM_ARM_EXPECT", "sim_arm_expect", ["handle_grasp", *ARM_ARGS])


def test_estimator_refuses_bad_input_and_keeps_its_belief(dds_domain, expected):
    peer = EstimatorPeer(dds_domain)
    try:
        joint, sensor = expected["joint"], expected["sensor"]
        pr = expected["prior"]
        peer.wait_matched()
        peer.estimate_pub.publish(estimate_msg(pr["x"], pr["y"], pr["yaw"], pr["std"]))
        peer.spin_until(lambda: outputs_caught_up(peer), "the prior's belief")
        send_step(peer, 7, expected["command_7"], joint, sensor, expected["after_7"])
        assert_state(peer, expected["after_7"])
        seen = len(peer.beliefs)

        step8 = expected["command_8"]
        peer.command_pub.publish(command_msg(8, step8))

        def bad_contact(spoil):
            m = contact_msg(8, step8["distance"], joint, sensor)
            spoil(m)
            return m

        def dup_joint(m):
            m.joint_names = [joint, joint]
            m.joint_positions = [step8["distance"]] * 2

        def dup_sensor(m):
            m.sensor_names, m.touched, m.forces = [sensor, sensor], [True, True], [1.0, 1.0]

        def other_arm(m):
            m.joint_names = ["wam/base_yaw_joint"]

        def huge_string(m):
            m.sensor_names = ["s" * MILLION]

        def huge_array(m):
            m.forces = [1.0] * MILLION

        def bad_outcome(m):
            m.outcome = 9

        prefix = "refused /wrt/contact_observation (command 8): "
        cases = [
            (dup_joint, f'joint_names has duplicate "{joint}"'),
            (dup_sensor, f'sensor_names has duplicate "{sensor}"'),
            (other_arm, 'the joint set is not the arm of command 8: joint_names has "wam/'),
            (huge_string, "sensor_names[0] is 1000000 bytes long, more than max_string_length"),
            (huge_array, "forces has 1000000 elements, more than max_array_length = 1000"),
            (bad_outcome, "outcome 9 is not one of 0..=3"),
        ]
        for spoil, needle in cases:
            peer.contact_pub.publish(bad_contact(spoil))
            peer.wait_warning(prefix + needle)

        bad_command = command_msg(9, step8)
        bad_command.trajectory.joint_names = [joint, joint]
        peer.command_pub.publish(bad_command)
        peer.wait_warning(
            "refused /wrt/trajectory_command (command 9): trajectory.joint_names has duplicate"
        )
        # Command 9 was not remembered: only command 8 is pending.
        peer.contact_pub.publish(contact_msg(9, step8["distance"], joint, sensor))
        peer.wait_warning("unknown command id 9 (1 pending)")

        assert all(w.endswith("belief unchanged") for w in peer.warnings() if "contact" in w)
        assert all(
            b.entropy == expected["after_7"]["entropy"] for b in peer.beliefs[seen:]
        ), "bad input changed the belief"
        assert_state(peer, expected["after_7"])

        # Alive, and from the belief as it was: the good answer gives the library's numbers.
        send_step(peer, 8, step8, joint, sensor, expected["after_8"], command_sent=True)
        assert_state(peer, expected["after_8"])
        assert peer.proc.poll() is None
        code, err = peer.stop()
        assert code == 0, err
    finally:
        peer.close()


def test_sim_arm_refuses_bad_input_and_keeps_its_motion(dds_domain, arm_expected):
    # A slow playback, so that a second command surely arrives while the first one plays.
    peer = ArmPeer(dds_domain, ["-p", "joint_speed:=2.0"])
    try:
        want = arm_expected
        peer.spin_until(lambda: peer.estimates and len(peer.joints) >= 3, "joint states")
        peer.spin_until(
            lambda: peer.command_pub.get_subscription_count() > 0, "the node's subscription"
        )
        home = list(peer.joints[-1].position)

        def bad(spoil):
            m = arm_command_msg(3, want)
            spoil(m)
            return m

        def dup(m):
            # A new list: the message holds the expected answer's list itself.
            names = list(m.trajectory.joint_names)
            names[1] = names[0]
            m.trajectory.joint_names = names

        def huge_name(m):
            m.wrt_name = "w" * MILLION

        def huge_array(m):
            m.trajectory.points[0].positions = [0.0] * MILLION

        prefix = "refused /wrt/trajectory_command (command 3): "
        cases = [
            (dup, f'trajectory.joint_names has duplicate "{want["joint_names"][0]}"'),
            (huge_name, "wrt_name is 1000000 bytes long, more than max_string_length = 256"),
            (
                huge_array,
                "trajectory.points[0].positions has 1000000 elements, more than "
                "max_array_length = 1000",
            ),
        ]
        for spoil, needle in cases:
            peer.command_pub.publish(bad(spoil))
            peer.spin_until(
                lambda: any(w.startswith(prefix + needle) for w in peer.warnings()),
                f"the warning {needle!r}",
            )
        # Nothing moved and nothing was answered.
        n = len(peer.joints)
        peer.spin_until(lambda: len(peer.joints) >= n + 3, "more joint states")
        assert all(list(j.position) == home for j in peer.joints), "a refused command moved"
        assert not peer.contacts

        # A command while a motion plays is refused and the motion goes on unchanged: the answer
        # is exactly the library's for the first command, and the second is never answered.
        peer.command_pub.publish(arm_command_msg(7, want))
        peer.spin_until(lambda: list(peer.joints[-1].position) != home, "the motion")
        peer.command_pub.publish(arm_command_msg(8, want))
        peer.spin_until(
            lambda: any(
                w.startswith("refused /wrt/trajectory_command (command 8): the arm is still moving")
                for w in peer.warnings()
            ),
            "the still-moving warning",
        )
        peer.spin_until(lambda: peer.contacts, "the answer to command 7")
        c = peer.contacts[0]
        assert c.command_id == 7
        assert list(c.joint_positions) == want["joint_positions"]
        assert list(c.touched) == want["touched"]
        assert list(c.forces) == want["forces"]
        assert list(c.finger_angles) == want["finger_angles"]

        # Alive: the next command is run and answered; command 8 never was.
        peer.command_pub.publish(arm_command_msg(9, want))
        peer.spin_until(lambda: len(peer.contacts) >= 2, "the answer to command 9")
        assert [c.command_id for c in peer.contacts] == [7, 9]
        assert peer.proc.poll() is None
        code, err = peer.stop()
        assert code == 0, err
    finally:
        peer.close()


def test_selector_refuses_bad_contacts_and_beliefs_and_finishes_its_episode(dds_domain):
    # The selector's inputs are the belief and the arm's contact. Its state is the command it
    # waits for: a refused message must neither answer it, nor abort the episode, nor start a
    # new command; the good answer afterwards then ends the episode as it would have.
    graph = Graph(dds_domain)
    try:
        graph.start_selector("command_subscribers:=1")
        belief_pub = graph.node.create_publisher(Belief, "/wrt/belief", SELECTOR_LATCHED)
        cell = probe_world.cell_of(SCENARIO, TRUE_POSE)
        belief_pub.publish(point_belief(cell, 0))
        while not (reply := graph.call_start()).success:
            # refused with the reason until the latched belief has reached the selector
            assert "no belief" in reply.message, reply.message
        graph.spin_until(lambda: graph.commands and graph.statuses, "the first command")
        command = graph.commands[0]

        def contact(spoil):
            m = probe_world.answer(SCENARIO, command, TRUE_POSE)
            spoil(m)
            return m

        def dup_sensor(m):
            m.sensor_names, m.touched, m.forces = [m.sensor_names[0]] * 2, [True] * 2, [1.0] * 2

        def huge_forces(m):
            m.forces = [1.0] * MILLION

        def huge_name(m):
            m.sensor_names = ["s" * MILLION]

        def bad_outcome(m):
            m.outcome = 200

        cases = [
            (contact(dup_sensor), "sensor_names has duplicate"),
            (contact(huge_forces), "forces has 1000000 elements"),
            (contact(huge_name), "sensor_names[0] is 1000000 bytes long"),
            (contact(bad_outcome), "outcome"),
        ]
        graph.spin_until(
            lambda: graph.contact_pub.get_subscription_count() >= 1, "the selector's contact reader"
        )
        for msg, needle in cases:
            seen = len(graph.logs)
            graph.contact_pub.publish(msg)
            graph.spin_until(
                lambda: any(
                    "refused /wrt/contact_observation" in log.msg and needle in log.msg
                    for log in graph.logs[seen:]
                ),
                f"the warning naming {needle!r}",
            )
        too_big = point_belief(cell, command.command_id)
        too_big.cell_indices = list(range(MILLION))
        too_big.probabilities = [1.0 / MILLION] * MILLION
        seen = len(graph.logs)
        belief_pub.publish(too_big)
        graph.spin_until(
            lambda: any("refused /wrt/belief" in log.msg and "cell_indices" in log.msg
                        for log in graph.logs[seen:]),
            "the warning naming cell_indices",
        )
        # Unchanged: still the one command, still waiting (no final status), still alive.
        assert len(graph.commands) == 1
        assert not any(s.done for s in graph.statuses), graph.statuses
        assert graph.procs["wrt_selector"].poll() is None
        graph.answer(command)
        belief_pub.publish(point_belief(cell, command.command_id))
        graph.spin_until(lambda: any(s.done for s in graph.statuses), "the final status")
        final = graph.statuses[-1]
        assert final.success and final.ending == "success", final
        assert len(graph.commands) == 1
        code, _, _ = graph.stop("wrt_selector")
        assert code == 0
    finally:
        graph.close()
