"""The episode as a ROS 2 action: wrt_selector's `~/execute_grasp` (wrt_msgs/action/ExecuteGrasp)
driven by rclpy's ActionClient.

The real belief_estimator and wrt_selector run on the probe scenario (config/demo.toml); rclpy
plays the arm: it answers every command with the point robot of tests/ros/probe_world.py and
serves the arm's `/wam/go_home`, counting its calls. A goal gets one feedback per decision and a
result; a cancel stops the episode before its next command and sends the arm home; goals while an
episode runs or before any belief are rejected with a reason on /rosout; a client that goes away
mid-goal leaves the server able to serve the next one.
"""

import time

import pytest
import rclpy
from action_msgs.msg import GoalStatus, GoalStatusArray
from geometry_msgs.msg import PoseWithCovarianceStamped
from peer import LATCHED
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from std_srvs.srv import Trigger
from test_selector import DEADLINE, SCENARIO, Graph, publish_estimate
from wrt_msgs.action import ExecuteGrasp

ACTION = "/wrt_selector/execute_grasp"


class ArmGraph(Graph):
    """The test's rclpy node: the arm (answers and /wam/go_home) and action clients."""

    def __init__(self, domain):
        super().__init__(domain)
        self.homed = []
        self.node.create_service(Trigger, "/wam/go_home", self.go_home)
        self.answered = set()

    def go_home(self, request, response):
        # The commands sent so far, at the call: none may follow it.
        self.homed.append(len(self.commands))
        response.success = True
        response.message = "going home"
        return response

    def start_nodes(self):
        self.start_estimator()
        self.start_selector()
        pub = self.node.create_publisher(PoseWithCovarianceStamped, "/wrt/initial_estimate", LATCHED)
        publish_estimate(self, pub)
        self.spin_until(lambda: self.beliefs, "the prior belief")
        return pub

    def answer_new(self, keep=None):
        """Answers every command not answered yet (all but those `keep` holds back)."""
        for c in self.commands:
            if c.command_id not in self.answered and (keep is None or not keep(c)):
                self.answered.add(c.command_id)
                self.answer(c, subscribers=2)

    def client(self, node=None, ex=None):
        """An ActionClient of the selector's action on `node` (spun by `ex`; default this
        peer's), once the server is ready. Sending at once is safe: the selector answers a goal
        only once its reply writer has matched this client's reply reader."""
        node, ex = node or self.node, ex or self.ex
        client = ActionClient(node, ExecuteGrasp, ACTION)
        deadline = time.monotonic() + DEADLINE
        while not client.server_is_ready():
            assert time.monotonic() < deadline, "the action server"
            self.check_alive()
            ex.spin_once(timeout_sec=0.05)
        return client

    def send(self, client, goal, feedback=None):
        """Sends `goal`; returns its handle once answered."""
        future = client.send_goal_async(goal, feedback_callback=feedback)
        self.spin_until(future.done, "the goal's response")
        return future.result()

    def result(self, handle, answer=True):
        """The goal's result, the rclpy arm answering the commands meanwhile."""
        future = handle.get_result_async()
        deadline = time.monotonic() + 3 * DEADLINE
        while not future.done():
            assert time.monotonic() < deadline, "no result"
            if answer:
                self.answer_new()
            self.ex.spin_once(timeout_sec=0.05)
        return future.result()


@pytest.fixture
def graph(dds_domain):
    g = ArmGraph(dds_domain)
    yield g
    g.close()


def test_a_goal_runs_the_episode_with_feedback_per_decision_and_a_result(graph):
    graph.start_selector()
    client = graph.client()
    before = graph.send(client, ExecuteGrasp.Goal())
    assert not before.accepted, "no belief yet"
    graph.spin_until(
        lambda: any("no belief" in w and "rejected" in w for w in graph.warnings("wrt_selector")),
        "the reason on /rosout",
    )
    graph.start_estimator()
    pub = graph.node.create_publisher(PoseWithCovarianceStamped, "/wrt/initial_estimate", LATCHED)
    publish_estimate(graph, pub)
    graph.spin_until(lambda: graph.beliefs, "the prior belief")

    # This node having the belief says nothing of the selector having it: until it has, the
    # goal is rejected for that reason (and starts nothing), so send it again.
    feedback = []
    deadline = time.monotonic() + DEADLINE
    while True:
        warned = len(graph.warnings("wrt_selector"))
        handle = graph.send(client, ExecuteGrasp.Goal(controller="robust-ig"), feedback.append)
        if handle.accepted:
            break
        graph.spin_until(lambda: len(graph.warnings("wrt_selector")) > warned, "the reason")
        assert "no belief" in graph.warnings("wrt_selector")[-1], graph.warnings("wrt_selector")
        assert time.monotonic() < deadline, "the selector never had the belief"
    graph.spin_until(lambda: graph.commands, "the first command")
    busy = graph.send(client, ExecuteGrasp.Goal())
    assert not busy.accepted, "an episode runs"
    graph.spin_until(
        lambda: any("running" in w and "rejected" in w for w in graph.warnings("wrt_selector")),
        "the busy reason on /rosout",
    )

    res = graph.result(handle)
    assert res.status == GoalStatus.STATUS_SUCCEEDED, res
    r = res.result
    assert r.success and r.ending == "success" and "P(G)" in r.detail, r
    assert r.attempts == len(graph.commands)
    assert r.belief_command_id == graph.commands[-1].command_id
    assert r.entropy >= 0.0 and 0.0 <= r.goal_probability <= 1.0
    # one feedback per decision, in order, each the status published for it
    graph.spin_until(lambda: len(feedback) >= len(graph.commands), "every feedback")
    got = [f.feedback.status for f in feedback]
    assert [s.attempt for s in got] == list(range(1, len(graph.commands) + 1))
    assert [s.command_id for s in got] == [c.command_id for c in graph.commands]
    assert not any(s.done for s in got)
    graph.spin_until(lambda: any(s.done for s in graph.statuses), "the final status")
    assert [s.command_id for s in graph.statuses if not s.done] == [s.command_id for s in got]
    assert graph.homed == [], "a goal that ends by itself does not send the arm home"
    for name in ("wrt_selector", "belief_estimator"):
        code, _, err = graph.stop(name)
        assert code == 0, err


def test_a_cancel_mid_episode_sends_no_command_and_the_arm_home(graph):
    graph.start_nodes()
    client = graph.client()
    handle = graph.send(client, ExecuteGrasp.Goal())
    assert handle.accepted
    graph.spin_until(lambda: graph.commands, "the first command")
    # the arm is "moving": the first command is not answered until the cancel is accepted
    cancel = handle.cancel_goal_async()
    graph.spin_until(cancel.done, "the cancel response")
    assert len(cancel.result().goals_canceling) == 1, cancel.result()
    assert graph.homed == [], "the arm is not sent home mid-motion"
    res = graph.result(handle)
    assert res.status == GoalStatus.STATUS_CANCELED, res
    assert res.result.ending == "canceled" and not res.result.success, res.result
    assert "home" in res.result.detail, res.result.detail
    assert graph.homed == [1], "home once, after the one command"
    assert len(graph.commands) == 1, "no command after the cancel"
    # the final status travels on its own topic: it may come after the result
    graph.spin_until(lambda: any(s.done for s in graph.statuses), "the final status")
    final = graph.statuses[-1]
    assert final.done and final.ending == "canceled", final
    # the next goal runs as usual
    again = graph.send(client, ExecuteGrasp.Goal())
    assert again.accepted
    assert graph.result(again).status == GoalStatus.STATUS_SUCCEEDED
    for name in ("wrt_selector", "belief_estimator"):
        code, _, err = graph.stop(name)
        assert code == 0, err


def test_a_client_that_goes_away_mid_goal_leaves_the_server_serving(graph):
    graph.start_nodes()
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=graph.domain)
    gone = rclpy.create_node("wrt_test_gone_client", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(gone)
    client = graph.client(gone, ex)
    future = client.send_goal_async(ExecuteGrasp.Goal(max_attempts=3))
    deadline = time.monotonic() + DEADLINE
    while not future.done():
        assert time.monotonic() < deadline, "no goal response for the second client"
        ex.spin_once(timeout_sec=0.05)
    assert future.result().accepted
    graph.spin_until(lambda: graph.commands, "the first command")
    # the client goes away before asking for its result
    client.destroy()
    ex.shutdown()
    gone.destroy_node()
    rclpy.shutdown(context=ctx)
    # its episode runs to its end
    deadline = time.monotonic() + 3 * DEADLINE
    while not any(s.done for s in graph.statuses):
        assert time.monotonic() < deadline, "the orphaned episode did not end"
        graph.answer_new()
        graph.ex.spin_once(timeout_sec=0.05)
    orphaned = graph.statuses[-1]
    assert orphaned.done and orphaned.attempt <= 3, orphaned
    # and a new client's goal is served, result and all
    mine = graph.client()
    handle = graph.send(mine, ExecuteGrasp.Goal())
    assert handle.accepted
    res = graph.result(handle)
    assert res.result.ending, res
    assert res.result.attempts == len(graph.commands) - orphaned.attempt
    graph.spin_until(
        lambda: any("never asked for its result" in w for w in graph.warnings("wrt_selector")),
        "the dropped result on /rosout",
    )
    # and the orphaned goal has left the executing goals of the status list
    statuses = []
    graph.node.create_subscription(
        GoalStatusArray, f"{ACTION}/_action/status", statuses.append, LATCHED
    )
    graph.spin_until(lambda: statuses, "the action's latched status list")
    executing = [g for g in statuses[-1].status_list if g.status == GoalStatus.STATUS_EXECUTING]
    assert executing == [], statuses[-1]
    for name in ("wrt_selector", "belief_estimator"):
        code, _, err = graph.stop(name)
        assert code == 0, err


def test_bad_goals_are_rejected_naming_the_field(graph):
    graph.start_nodes()
    client = graph.client()
    for goal, needle in [
        (ExecuteGrasp.Goal(controller="open-loop"), "goal field controller"),
        (ExecuteGrasp.Goal(max_attempts=20000), "goal field max_attempts"),
        (ExecuteGrasp.Goal(delta=1.5), "goal field delta"),
        (ExecuteGrasp.Goal(object="teapot"), "goal field object"),
    ]:
        h = graph.send(client, goal)
        assert not h.accepted, goal
        graph.spin_until(
            lambda n=needle: any(n in w for w in graph.warnings("wrt_selector")), needle
        )
    assert graph.commands == [], "no episode started"
    code, _, err = graph.stop("wrt_selector")
    assert code == 0, err
