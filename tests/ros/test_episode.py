"""Full episodes of the three nodes (sim_arm, belief_estimator, wrt_selector) over DDS.

The episode runs through launch-scripts/episode exactly as a user runs it (here already inside
the test run's network namespace, so it does not isolate again), on a coarse grid so that debug
builds stay quick: 5 x 5 x 5 relative transforms for the off-line tables, cached across runs in
the temporary folder, and a 5 x 5 x 5 belief grid. rclpy watches the ExecutionStatus sequence;
the episode is recorded with --record and the bag is checked. A second test starts the three
nodes by hand and lists every node, topic and type from rclpy.
"""

import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
import rclpy
import yaml
import discovery_stress as stress
from conftest import ROOT
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from wrt_msgs.msg import ExecutionStatus

# The selector's statuses are transient local: a late watcher gets the whole episode.
STATUS_QOS = QoSProfile(
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)
RELIABLE = QoSProfile(
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
    history=HistoryPolicy.KEEP_LAST,
)
OBJECT = "box"
# A seeded scenario that succeeds: sim_arm's draw of the true pose at level 1.
SEED = 3
EPISODE_DEADLINE = 600.0
# Loading the coarse models is seconds once their tables are cached (the episode test builds them).
LIST_DEADLINE = 120.0
CACHE = Path(os.environ.get("TMPDIR", "/tmp")) / "wrt-ros-episode-tables"


def coarse(text, section, axes):
    """`text` (a TOML file) with the axes of `[section]` replaced."""
    for axis, (resolution, half) in axes.items():
        line = f"{axis} = {{ resolution = {resolution}, half_extent = {half} }}"
        text, n = re.subn(
            rf"(\[{re.escape(section)}\][^\[]*?)^{axis} = \{{[^}}]*\}}",
            lambda m: m.group(1) + line,
            text,
            count=1,
            flags=re.M | re.S,
        )
        assert n == 1, f"no {axis} in [{section}]"
    return text


def write_coarse_params(d):
    """A params file in folder `d` for the three nodes: the shipped files with coarse grids."""
    grid = {"x": (0.01, 0.02), "y": (0.01, 0.02), "theta": (0.05, 0.1)}
    tables = d / "tables.toml"
    tables.write_text(coarse((ROOT / "config/tables.toml").read_text(), "relative", grid))
    experiment = d / "experiment.toml"
    experiment.write_text(coarse((ROOT / "config/experiment.toml").read_text(), "grid", grid))
    files = {"tables": str(tables), "experiment": str(experiment)}
    models = dict(files, tables_cache=str(CACHE))
    params = {
        "/**/sim_arm": {"ros__parameters": dict(files)},
        "/**/belief_estimator": {"ros__parameters": dict(models)},
        "/**/wrt_selector": {"ros__parameters": dict(models)},
    }
    path = d / "coarse.yaml"
    path.write_text(yaml.safe_dump(params))
    return path


@pytest.fixture(scope="module")
def coarse_params(tmp_path_factory):
    """`write_coarse_params` in a folder of the module."""
    return write_coarse_params(tmp_path_factory.mktemp("coarse"))


class Watcher:
    """rclpy watching /wrt/execution_status."""

    def __init__(self, domain):
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("wrt_test_watcher", context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.statuses = []
        self.node.create_subscription(
            ExecutionStatus, "/wrt/execution_status", self.statuses.append, STATUS_QOS
        )

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.05)

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.fixture
def watcher(dds_domain):
    w = Watcher(dds_domain)
    yield w
    w.close()


def test_a_full_episode_of_the_three_nodes_succeeds_and_is_recorded(
    watcher, dds_domain, coarse_params, tmp_path
):
    record = tmp_path / "run"
    env = dict(os.environ, ROS_DOMAIN_ID=str(dds_domain))
    proc = subprocess.Popen(
        [
            str(ROOT / "launch-scripts/episode"),
            "--object", OBJECT, "--seed", str(SEED), "--level", "1",
            "--params-file", str(coarse_params), "--record", str(record), "--debug",
        ],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        deadline = time.monotonic() + EPISODE_DEADLINE
        while proc.poll() is None:
            assert time.monotonic() < deadline, "the episode did not end"
            watcher.spin(0.2)
        watcher.spin(0.5)
        out, err = proc.communicate()
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=30)
    assert proc.returncode == 0, f"{out}\n{err}"
    assert out.strip().splitlines()[-2:] == ["outcome: success", f"recorded: {record}/bag"], out
    st = watcher.statuses
    assert st, f"rclpy saw no status; {out}"
    final, ongoing = st[-1], st[:-1]
    assert final.done and final.success and final.ending == "success", final
    assert all(not s.done for s in ongoing)
    assert [s.attempt for s in ongoing] == list(range(1, len(ongoing) + 1))
    assert len({s.command_id for s in ongoing}) == len(ongoing), "fresh command ids"
    # the episode ends on the last command (a goal grasp, chosen for its pre-image or, with
    # goals_inform, for its information gain)
    assert final.attempt == len(ongoing)
    assert (final.command_id, final.wrt_name) == (ongoing[-1].command_id, ongoing[-1].wrt_name)
    # the selector printed each status as a line, as rclpy saw them
    assert out.count("attempt ") == len(ongoing), out
    meta = yaml.safe_load((record / "bag/metadata.yaml").read_text())
    topics = {
        t["topic_metadata"]["name"]: t["message_count"]
        for t in meta["rosbag2_bagfile_information"]["topics_with_message_count"]
    }
    # the selector waited for the recorder before its first command: every one is in the bag
    assert topics.get("/wrt/trajectory_command") == len(ongoing), topics
    assert topics.get("/wrt/execution_status") == len(st), topics
    assert topics.get("/wrt/contact_observation", 0) >= len(ongoing), topics
    assert topics.get("/wrt/belief", 0) >= 1 and topics.get("/wam/joint_states", 0) > 0, topics
    # the recorded episode replays through the estimator's code to the same beliefs, bit for bit
    replay = os.environ.get("WRT_REPLAY", str(ROOT / "target/debug/wrt_replay"))
    rep = subprocess.run(
        [
            replay, str(record / "bag"),
            "--params-file", "config/belief_estimator.yaml", "--params-file", str(coarse_params),
            "-p", "model:=arm", "-p", f"object:={OBJECT}",
        ],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    assert rep.returncode == 0, f"{rep.stdout}\n{rep.stderr}"
    assert f"all {topics['/wrt/belief']} recorded beliefs reproduced" in rep.stdout, rep.stdout


EXECUTABLES = {
    "sim_arm": "WRT_SIM_ARM",
    "belief_estimator": "WRT_BELIEF_ESTIMATOR",
    "wrt_selector": "WRT_SELECTOR",
}


def start(name, domain, params, log_dir, *args):
    """Starts node `name`; its output goes to `log_dir/<name>.log`, not to a pipe nobody reads
    while the test spins (a full pipe would stall the node)."""
    exe = os.environ.get(EXECUTABLES[name], str(ROOT / "target/debug" / name))
    own = "config/wrt_selector.yaml" if name == "wrt_selector" else f"config/{name}.yaml"
    cmd = [exe, "--ros-args", "--params-file", own, "--params-file", str(params), *args]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    with open(log_dir / f"{name}.log", "w") as log:
        return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT,
                                text=True)


def log_tails(log_dir, names, lines=20):
    return "\n".join(
        f"--- {name}.log\n" + "\n".join((log_dir / f"{name}.log").read_text().splitlines()[-lines:])
        for name in names
    )


def test_rclpy_lists_every_node_topic_and_type(watcher, dds_domain, coarse_params, tmp_path):
    arm = ["-p", f"object:={OBJECT}"]
    procs = {
        "sim_arm": start("sim_arm", dds_domain, coarse_params, tmp_path, *arm),
        "belief_estimator": start("belief_estimator", dds_domain, coarse_params, tmp_path,
                                  "-p", "model:=arm", *arm),
        "wrt_selector": start("wrt_selector", dds_domain, coarse_params, tmp_path, "-p",
                              "model:=arm", *arm),
    }
    want = stress.GRAPH
    n = watcher.node

    def has(found, topics):
        got = {name: types for name, types in found}
        return all(t in got.get(topic, []) for topic, t in topics.items())

    def all_listed():
        nodes = set(map(tuple, n.get_node_names_and_namespaces()))
        return all((name, "/") in nodes for name in want) and all(
            has(n.get_publisher_names_and_types_by_node(name, "/"), pubs)
            and has(n.get_subscriber_names_and_types_by_node(name, "/"), subs)
            for name, (pubs, subs) in want.items()
        )

    try:
        deadline = time.monotonic() + LIST_DEADLINE
        while not all_listed():
            for name, p in procs.items():
                assert p.poll() is None, f"{name} exited\n{log_tails(tmp_path, [name])}"
            if time.monotonic() > deadline:
                nodes = set(map(tuple, n.get_node_names_and_namespaces()))
                seen = {
                    name: (n.get_publisher_names_and_types_by_node(name, "/"),
                           n.get_subscriber_names_and_types_by_node(name, "/"))
                    for name in want
                    if (name, "/") in nodes
                }
                pytest.fail(
                    f"not every node, topic and type was listed: nodes {sorted(nodes)}, "
                    f"endpoints {seen}\n{log_tails(tmp_path, procs)}"
                )
            watcher.spin(0.2)
        want_service = ("/wrt_selector/start_episode", ["std_srvs/srv/Trigger"])
        while want_service not in map(
            tuple, n.get_service_names_and_types_by_node("wrt_selector", "/")
        ):
            assert time.monotonic() < deadline, "no /wrt_selector/start_episode service"
            watcher.spin(0.2)
    finally:
        for name, p in procs.items():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        codes = {name: p.wait(timeout=30) for name, p in procs.items()}
    assert codes == {name: 0 for name in procs}, codes


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--level", "7"], "--level '7'"),
        (["--object", "cup"], "--object 'cup'"),
        (["--seed", "x"], "--seed 'x'"),
        (["--controller", "open-loop"], "--controller 'open-loop'"),
        (["--params-file", "/nonexistent.yaml"], "/nonexistent.yaml"),
        (["--frobnicate"], "--frobnicate"),
    ],
)
def test_the_launch_script_refuses_bad_arguments_before_building(args, needle):
    out = subprocess.run(
        [str(ROOT / "launch-scripts/episode"), *args], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 2 and needle in out.stderr, out


def test_the_launch_script_refuses_a_non_empty_record_folder(tmp_path):
    (tmp_path / "old").write_text("x")
    out = subprocess.run(
        [str(ROOT / "launch-scripts/episode"), "--record", str(tmp_path)],
        cwd=ROOT, capture_output=True, text=True,
    )
    assert out.returncode == 2 and "not empty" in out.stderr, out
