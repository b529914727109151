"""The rclpy side of the DDS tests: one participant on the test's domain beside the Rust node
processes it starts, shared by the test files (each adds its own topics in a subclass)."""

import json
import os
import signal
import subprocess
import time

import pytest
import rclpy
from conftest import ROOT
from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# The QoS of the nodes' latched topics (transient local, the latest sample).
LATCHED = QoSProfile(
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
# rcl_interfaces/msg/Log's WARN level.
WARN = 30


def exe(var, name, kind="bin"):
    """The command of a binary (or, with kind="example", an example) of wrt_nodes: the path in
    the environment variable `var` (tests/ros/run sets it to the built one), else cargo run."""
    path = os.environ.get(var)
    if path:
        return [path]
    return ["cargo", "run", "-q", "-p", "wrt_nodes", f"--{kind}", name, "--"]


def finished(var, name, args=(), env=None, timeout=30):
    """Runs binary `name` of wrt_nodes (see `exe`) to its end in the repository root, its output
    captured as text: a `--help` or a start that must be refused."""
    return subprocess.run(
        exe(var, name) + list(args),
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def expectation(var, name, args=()):
    """What the library computes for an input, as JSON: the nodes' `*_expect` examples, which
    call the core directly without DDS."""
    out = subprocess.run(
        exe(var, name, kind="example") + list(args),
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


class Peer:
    """An rclpy node (its own context and executor) on `domain`, beside the node processes it
    starts. `procs` are (name, command) pairs started after rclpy is initialised and before the
    rclpy node is created, as the tests always did; `watch` names the processes whose exit fails
    a wait. With `rosout`, every /rosout record is kept in `logs`."""

    deadline = 30.0

    def __init__(self, domain, name, procs=(), watch=None, rosout=True, **node_options):
        self.domain = domain
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.procs = {}
        for proc_name, cmd in procs:
            self.start(proc_name, cmd)
        self.watch = list(self.procs) if watch is None else list(watch)
        self.node = rclpy.create_node(name, context=self.ctx, **node_options)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.logs = []
        if rosout:
            self.node.create_subscription(Log, "/rosout", self.logs.append, 100)

    def start(self, name, cmd):
        """Starts `cmd` as process `name` on the peer's domain, from the repository root."""
        env = dict(os.environ, ROS_DOMAIN_ID=str(self.domain))
        self.procs[name] = subprocess.Popen(
            cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )

    def check_alive(self, names=None):
        """Raises AssertionError when one of the processes `names` (by default `watch`) has
        exited (not pytest.fail: a caller that retries on a timed-out wait must not retry on a
        dead node)."""
        for name in self.watch if names is None else names:
            p = self.procs.get(name)
            if p is not None and p.poll() is not None:
                out, err = p.communicate()
                raise AssertionError(f"{name} exited ({p.returncode}): {out}\n{err}")

    def failure_context(self):
        """What a timed-out wait reports besides what it waited for."""
        logs = [(log.name, log.level, log.msg) for log in self.logs]
        nodes = self.node.get_node_names_and_namespaces()
        return f"nodes {nodes}; /rosout: {logs}"

    def spin_until(self, pred, what, timeout=None, alive=None):
        """Spins until `pred()` holds; fails naming `what` (a text, or a function giving it)
        after `timeout` s (the class's `deadline`). Between spins it checks `alive`: the names
        of the processes that must keep running (by default `watch`), or a function that
        raises when what must run has stopped."""
        deadline = time.monotonic() + (self.deadline if timeout is None else timeout)
        if alive is None or not callable(alive):
            names = alive
            alive = lambda: self.check_alive(names)  # noqa: E731
        while time.monotonic() < deadline:
            alive()
            self.ex.spin_once(timeout_sec=0.05)
            if pred():
                return
        what = what() if callable(what) else what
        pytest.fail(f"timed out waiting for {what}; {self.failure_context()}")

    def call(self, srv_type, name, request, attempt, timeout=None):
        """A service call with a timeout of `attempt` s per try and retries until `timeout`:
        the first reply from a new server may be lost. Too short an attempt runs a
        non-idempotent service twice."""
        client = self.node.create_client(srv_type, name)
        deadline = time.monotonic() + (self.deadline if timeout is None else timeout)
        self.spin_until(client.service_is_ready, f"service {name}", timeout)
        while time.monotonic() < deadline:
            future = client.call_async(request)
            attempt_end = min(deadline, time.monotonic() + attempt)
            while time.monotonic() < attempt_end and not future.done():
                self.ex.spin_once(timeout_sec=0.05)
            if future.done():
                self.node.destroy_client(client)
                return future.result()
        pytest.fail(f"no reply from {name}")

    def warnings(self, node):
        """The /rosout warnings of `node`, in order."""
        return [log.msg for log in self.logs if log.level == WARN and log.name == node]

    def stop(self, name, sig=signal.SIGINT, timeout=15):
        """Sends `sig` to process `name` and waits `timeout` s for it to exit (failing the test
        if it does not); returns its exit status, stdout and stderr."""
        p = self.procs[name]
        if p.poll() is None:
            p.send_signal(sig)
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
            pytest.fail(f"{name} ignored {sig!r}: {err}")
        return p.returncode, out, err

    def close(self):
        """Kills the processes still running, then shuts the rclpy side down."""
        for p in self.procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)
