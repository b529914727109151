"""SROS2: the nodes under ROS_SECURITY_* (nodes/src/ros/security.rs), with keystores made by
launch-scripts/keystore and by sros2 itself (`ros2 security create_keystore` / `create_enclave`,
tests/ros/sros2_keystore.py). A node refuses to start under Enforce without its enclave's files,
with an expired certificate, a certificate of another CA or a permissions document whose
signature fails, naming the reason; an unsecured participant (rclpy: the Fast DDS of the wheels
has no security) neither reads a secured sim_arm's joint states nor gets a command executed.
Secured discovery completes to the full graph (as the Rust graph_watcher sees it), and a node
that is not admitted leaves a partial graph that the selector and the watcher name."""

import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import discovery_stress as stress
import pytest
import yaml
from bench_security import coarse_scenario, write_stream
from conftest import ROOT, NodeProcess
from peer import LATCHED, Peer, exe
from sros2_keystore import ros2_security
from sensor_msgs.msg import JointState
from test_episode import EPISODE_DEADLINE, OBJECT, SEED, coarse_params  # noqa: F401 (a fixture)
from test_keystore import ENCLAVES
from wrt_msgs.msg import Belief, TrajectoryCommand

KEYSTORE = str(ROOT / "launch-scripts" / "keystore")
ARM = "/wrt/sim_arm"
SIM_ARM_ARGS = ["--ros-args", "--params-file", "config/sim_arm.yaml", "-p", "sample_seed:=-1",
                "-p", "joint_state_rate_hz:=50.0"]
UP = "sim_arm /sim_arm up:"
ESTIMATOR_ARGS = ["--ros-args", "--params-file", "config/belief_estimator.yaml"]
PRIOR = "new prior from /wrt/initial_estimate"


def openssl(*args):
    r = subprocess.run(["openssl", *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture
def keystore(tmp_path, dds_domain):
    """A fresh keystore for the test's domain."""
    ks = tmp_path / "keystore"
    r = subprocess.run([KEYSTORE, "--domain", str(dds_domain), ks], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return ks


def secured_env(domain, keystore, strategy="Enforce", **extra):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_SECURITY_ENABLE="true",
               ROS_SECURITY_STRATEGY=strategy, ROS_SECURITY_KEYSTORE=str(keystore),
               RUST_BACKTRACE="0")
    env.pop("ROS_SECURITY_ENCLAVE_OVERRIDE", None)
    env.update(extra)
    return env


def sim_arm(env, enclave=ARM, timeout=60):
    """Runs sim_arm to its end (a refused start); returns the completed process."""
    args = [*SIM_ARM_ARGS, "--enclave", enclave] if enclave else SIM_ARM_ARGS
    return subprocess.run(exe("WRT_SIM_ARM", "sim_arm") + args, cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def refused(r, *needles):
    assert r.returncode != 0, r.stderr
    assert UP not in r.stderr
    for n in needles:
        assert n in r.stderr, r.stderr


def test_enforce_refuses_to_start_without_the_enclaves_files(dds_domain, keystore, tmp_path):
    enclave = keystore / "enclaves/wrt/sim_arm"
    for name in ["cert.pem", "key.pem", "permissions.p7s", "governance.p7s",
                 "identity_ca.cert.pem", "permissions_ca.cert.pem"]:
        saved = tmp_path / name
        shutil.move(enclave / name, saved)
        r = sim_arm(secured_env(dds_domain, keystore))
        refused(r, f"{enclave / name} is missing", "ROS_SECURITY_STRATEGY=Enforce")
        shutil.move(saved, enclave / name)
    refused(sim_arm(secured_env(dds_domain, keystore), enclave="/wrt/nobody"),
            f"{keystore / 'enclaves/wrt/nobody'} is missing")
    refused(sim_arm(secured_env(dds_domain, "")), "ROS_SECURITY_KEYSTORE is not set")
    # the override wins over --enclave
    refused(sim_arm(secured_env(dds_domain, keystore, ROS_SECURITY_ENCLAVE_OVERRIDE="/wrt/x")),
            "enclave /wrt/x", f"{keystore / 'enclaves/wrt/x'} is missing")


def test_permissive_without_files_starts_unsecured_and_warns(dds_domain, keystore):
    p = NodeProcess(exe("WRT_SIM_ARM", "sim_arm") + [*SIM_ARM_ARGS, "-e", "/wrt/nobody"],
                    secured_env(dds_domain, keystore, strategy="Permissive"))
    try:
        p.wait_ready(UP, 60)
        assert "running UNSECURED" in p.log() and "enclaves/wrt/nobody is missing" in p.log()
    finally:
        assert p.stop() == 0


def expired_copy(keystore, enclave_dir, tmp_path):
    """A certificate for the enclave's own key and subject, signed by the keystore's CA, valid
    only in 2020."""
    d = tmp_path / "ca"
    d.mkdir()
    (d / "index.txt").write_text("")
    (d / "serial").write_text("1000\n")
    (d / "ca.cnf").write_text(
        "[ca]\ndefault_ca = c\n[c]\n"
        f"database = {d}/index.txt\nnew_certs_dir = {d}\nserial = {d}/serial\n"
        "default_md = sha256\npolicy = p\nemail_in_dn = no\n[p]\ncommonName = supplied\n")
    (d / "req.cnf").write_text("[req]\nprompt = no\ndistinguished_name = dn\n[dn]\n"
                               "CN = /wrt/sim_arm\n")
    openssl("req", "-new", "-config", d / "req.cnf", "-key", enclave_dir / "key.pem",
            "-out", d / "req.csr")
    openssl("ca", "-batch", "-config", d / "ca.cnf", "-cert", keystore / "public/ca.cert.pem",
            "-keyfile", keystore / "private/ca.key.pem", "-in", d / "req.csr",
            "-startdate", "20200101000000Z", "-enddate", "20201231000000Z", "-notext",
            "-out", enclave_dir / "cert.pem")


def test_an_expired_certificate_is_refused_at_start(dds_domain, keystore, tmp_path):
    enclave = keystore / "enclaves/wrt/sim_arm"
    expired_copy(keystore, enclave, tmp_path)
    # still the CA's, for the same subject
    openssl("verify", "-no_check_time", "-CAfile", keystore / "public/ca.cert.pem",
            enclave / "cert.pem")
    refused(sim_arm(secured_env(dds_domain, keystore)), "DDS Security refused",
            "Certificate of CN=/wrt/sim_arm expired at 2020-12-31")


def test_a_permissions_document_with_a_bad_signature_is_refused_at_start(dds_domain, keystore):
    p7s = keystore / "enclaves/wrt/sim_arm/permissions.p7s"
    text = p7s.read_text()
    assert "<topic>rt/wam/pose</topic>" in text
    p7s.write_text(text.replace("<topic>rt/wam/pose</topic>", "<topic>rt/*</topic>", 1))
    refused(sim_arm(secured_env(dds_domain, keystore)), "DDS Security refused",
            "Validating local permissions failed",
            "Contents hash in signature does not match actual content")


def test_a_certificate_of_another_ca_is_refused_at_start(dds_domain, keystore, tmp_path):
    enclave = keystore / "enclaves/wrt/sim_arm"
    openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes",
            "-keyout", tmp_path / "other.key.pem", "-out", tmp_path / "other.cert.pem",
            "-days", "30", "-subj", "/CN=otherCA")
    openssl("req", "-new", "-key", enclave / "key.pem", "-subj", "/CN=x", "-out", tmp_path / "r.csr")
    openssl("x509", "-req", "-in", tmp_path / "r.csr", "-CA", tmp_path / "other.cert.pem",
            "-CAkey", tmp_path / "other.key.pem", "-days", "30", "-out", enclave / "cert.pem")
    refused(sim_arm(secured_env(dds_domain, keystore)), "DDS Security refused",
            "does not verify against identity CA")


class Intruder(Peer):
    """An unsecured rclpy participant: listens to the joint states, commands the arm."""

    def __init__(self, domain):
        super().__init__(domain, "intruder", rosout=False)
        self.joints = []
        self.node.create_subscription(JointState, "/wam/joint_states", self.joints.append, 10)
        self.beliefs = []
        self.node.create_subscription(Belief, "/wrt/belief", self.beliefs.append, LATCHED)
        self.command = self.node.create_publisher(TrajectoryCommand, "/wrt/trajectory_command", 10)

    def attack(self, seconds):
        """Publishes a command every 0.2 s for `seconds`, spinning between."""
        m = TrajectoryCommand()
        m.command_id = 4242
        m.wrt_name = "intruder"
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.command.publish(m)
            t = time.monotonic() + 0.2
            while time.monotonic() < t:
                self.ex.spin_once(timeout_sec=0.05)


def test_an_unsecured_intruder_reads_nothing_and_commands_nothing(dds_domain, keystore):
    intruder = Intruder(dds_domain)
    arm = NodeProcess(exe("WRT_SIM_ARM", "sim_arm") + [*SIM_ARM_ARGS, "-e", ARM],
                      secured_env(dds_domain, keystore))
    est = NodeProcess(exe("WRT_BELIEF_ESTIMATOR", "belief_estimator")
                      + [*ESTIMATOR_ARGS, "-e", "/wrt/belief_estimator"],
                      secured_env(dds_domain, keystore))
    try:
        arm.wait_ready(UP, 60)
        # the secured estimator hears the secured arm and publishes its belief
        est.wait_ready(PRIOR, 60)
        intruder.attack(8.0)
        assert intruder.joints == [] and intruder.beliefs == []
        assert intruder.node.count_publishers("/wam/joint_states") == 0
        assert intruder.node.count_publishers("/wrt/belief") == 0
        assert est.stop() == 0
        after_up = arm.lines[[i for i, l in enumerate(arm.lines) if UP in l][0] + 1:]
        assert after_up == [], arm.log()
        assert arm.stop() == 0
        # sim_arm published all along, to nobody but itself
        assert "messages published on each of /wam/joint_states" in arm.log()
        # The control: the same intruder against an unsecured sim_arm reads and commands it.
        plain = NodeProcess(exe("WRT_SIM_ARM", "sim_arm") + SIM_ARM_ARGS,
                            dict(os.environ, ROS_DOMAIN_ID=str(dds_domain)))
        plain_est = NodeProcess(exe("WRT_BELIEF_ESTIMATOR", "belief_estimator") + ESTIMATOR_ARGS,
                                dict(os.environ, ROS_DOMAIN_ID=str(dds_domain)))
        try:
            plain.wait_ready(UP, 60)
            plain_est.wait_ready(PRIOR, 60)
            def answered():
                return plain.lines[[i for i, l in enumerate(plain.lines) if UP in l][0] + 1:]
            deadline = time.monotonic() + 30
            while not (intruder.joints and intruder.beliefs and answered()) \
                    and time.monotonic() < deadline:
                intruder.attack(0.5)
            assert intruder.joints and intruder.beliefs, plain.log()
            # sim_arm took the command up (and refused it: it has no trajectory)
            assert answered(), plain.log()
        finally:
            plain.stop()
            plain_est.stop()
    finally:
        arm.stop()
        est.stop()
        intruder.close()


def after_up(proc):
    """What a started sim_arm logged after its start-up line."""
    i = [i for i, line in enumerate(proc.lines) if UP in line]
    return proc.lines[i[0] + 1:] if i else []


def test_permissions_are_enforced_the_estimator_cannot_command_the_arm(dds_domain, keystore):
    """A Rust publisher of TrajectoryCommands in the estimator's enclave (its grant subscribes
    to /wrt/trajectory_command, does not publish it) is refused the topic, and the secured arm
    takes up nothing; the same publisher in the selector's enclave is heard (secured Rust nodes
    do talk)."""
    cmd = exe("WRT_COMMAND_PUBLISHER", "command_publisher", kind="example")
    arm = NodeProcess(exe("WRT_SIM_ARM", "sim_arm") + [*SIM_ARM_ARGS, "-e", ARM],
                      secured_env(dds_domain, keystore))
    try:
        arm.wait_ready(UP, 60)
        r = subprocess.run(cmd + ["10", "--ros-args", "-e", "/wrt/belief_estimator"], cwd=ROOT,
                           env=secured_env(dds_domain, keystore), capture_output=True, text=True,
                           timeout=60)
        assert r.returncode != 0, r.stderr
        assert "Not allowed to create a DataWriter to topic rt/wrt/trajectory_command" in r.stderr, r.stderr
        assert "publishing" not in r.stderr
        time.sleep(2.0)
        assert after_up(arm) == [], arm.log()
        # the control: in the selector's enclave (and under its name) the commands arrive
        ok = subprocess.run(cmd + ["50", "--ros-args", "-r", "__node:=wrt_selector",
                                   "-e", "/wrt/wrt_selector"], cwd=ROOT,
                            env=secured_env(dds_domain, keystore), capture_output=True,
                            text=True, timeout=60)
        assert ok.returncode == 0, ok.stderr
        deadline = time.monotonic() + 10
        while not after_up(arm) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert any("900" in line or "command" in line for line in after_up(arm)), arm.log()
    finally:
        assert arm.stop() == 0


def test_a_secured_estimator_answers_every_contact_of_a_stream(dds_domain, keystore, tmp_path):
    """`command_publisher --stream` (the contact source in sim_arm's enclave, the commands and
    the /wrt/belief reader in the selector's) against a secured estimator, as
    tests/ros/bench_security.py times it: every contact is answered by the belief of its
    command, and each latency is measured."""
    stream = tmp_path / "stream.json"
    write_stream(stream, 6, 3)
    est = NodeProcess(exe("WRT_BELIEF_ESTIMATOR", "belief_estimator")
                      + [*ESTIMATOR_ARGS, "-p", f"probe_scenario:={coarse_scenario(tmp_path)}",
                         "-e", "/wrt/belief_estimator"], secured_env(dds_domain, keystore))
    try:
        est.wait_ready(" up: ", 60)
        r = subprocess.run(exe("WRT_COMMAND_PUBLISHER", "command_publisher", kind="example")
                           + ["--stream", str(stream), "--hz", "50", "--ros-args", "-e", ARM],
                           cwd=ROOT, env=secured_env(dds_domain, keystore), capture_output=True,
                           text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        ms = json.loads(r.stdout)["contact_to_belief_ms"]
        assert len(ms) == 6 and all(0 < x < 30e3 for x in ms), ms
        log = est.log(last=100)
        for i in range(1, 7):
            assert f"belief updated from command {i}:" in log, log
        assert log.count(PRIOR) == 2, log
    finally:
        assert est.stop() == 0


@pytest.mark.parametrize("case", ["missing", "hz", "hz-alone", "count", "hex", "empty"])
def test_command_publisher_stream_refuses_bad_input(case, tmp_path):
    """`command_publisher --stream` names what is wrong with its arguments or its file, before
    it opens DDS."""
    good = tmp_path / "stream.json"
    write_stream(good, 2, 2)
    bad_hex = tmp_path / "bad.json"
    bad_hex.write_text(json.dumps({"estimate": "0g", "batches": []}))
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"estimate": json.loads(good.read_text())["estimate"],
                                 "batches": [{"pairs": []}]}))
    args, needle = {
        "missing": (["--stream", str(tmp_path / "none.json")], f"--stream {tmp_path / 'none.json'}"),
        "hz": (["--stream", str(good), "--hz", "0"], "--hz 0: must be a positive rate"),
        "hz-alone": (["--hz", "10"], "--hz is for --stream"),
        "count": (["--stream", str(good), "5"], "--stream takes neither COUNT"),
        "hex": (["--stream", str(bad_hex)], "estimate: not hex at 0"),
        "empty": (["--stream", str(empty)], "no (command, contact) pair"),
    }[case]
    r = subprocess.run(exe("WRT_COMMAND_PUBLISHER", "command_publisher", kind="example") + args,
                       cwd=ROOT, env=dict(os.environ, RUST_BACKTRACE="0"), capture_output=True,
                       text=True, timeout=60)
    assert r.returncode != 0, r.stderr
    assert needle in r.stderr, r.stderr
    assert "contacts timed" not in r.stderr


def granted(keystore, enclave, action):
    """The topics that `enclave`'s permissions document lists under `action` (publish,
    subscribe)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(keystore / f"enclaves{enclave}/permissions.xml").getroot()
    return {t.text for a in root.iter(action) for t in a.iter("topic")}


NODE_LINE = re.compile(r"^\[(DEBUG|INFO|WARN|ERROR)\] \[sim_arm\]: ")


def node_lines_after_up(proc):
    """What a started sim_arm itself logged after its start-up line (not RustDDS's records)."""
    return [line for line in after_up(proc) if NODE_LINE.match(line)]


def test_the_arm_refuses_a_remote_writer_its_permissions_do_not_grant(dds_domain, keystore):
    """The receiver's check (DDS Security's check_remote_datawriter): a participant that skips
    its own local checks (`command_publisher --skip-local-checks`, RustDDS's builtin access
    control that allows every local DataWriter) creates a /wrt/trajectory_command writer in the
    estimator's enclave and publishes. It is authenticated, and its real signed permissions
    (which do not grant that topic) reach the arm at authentication: the arm refuses the remote
    writer, names it and its participant in RustDDS's log, never matches it and takes up none of
    its commands. The same publisher in the selector's enclave is heard (the control: skipping
    the local checks does not keep a publisher from being heard)."""
    topic = "rt/wrt/trajectory_command"
    assert topic not in granted(keystore, "/wrt/belief_estimator", "publish")
    assert topic in granted(keystore, "/wrt/belief_estimator", "subscribe")
    assert topic in granted(keystore, "/wrt/wrt_selector", "publish")
    cmd = exe("WRT_COMMAND_PUBLISHER", "command_publisher", kind="example")
    arm = NodeProcess(exe("WRT_SIM_ARM", "sim_arm") + [*SIM_ARM_ARGS, "-e", ARM],
                      secured_env(dds_domain, keystore, RUST_LOG="rustdds=warn"))
    try:
        arm.wait_ready(UP, 60)
        rogue = subprocess.run(cmd + ["30", "--skip-local-checks", "--ros-args",
                                      "-e", "/wrt/belief_estimator"], cwd=ROOT,
                               env=secured_env(dds_domain, keystore), capture_output=True,
                               text=True, timeout=60)
        # its own access control let it create the writer and publish
        assert rogue.returncode == 0, rogue.stderr
        assert "publishing 30 commands on /wrt/trajectory_command" in rogue.stderr, rogue.stderr
        prefix = re.search(r"participant ([0-9a-f]{24}), local checks skipped", rogue.stderr)
        assert prefix, rogue.stderr
        refusal = re.compile(
            rf"WARN +rustdds::discovery::secure_discovery\] Access control refuses remote "
            rf"DataWriter GUID \{{{prefix[1]} .*\}} of authenticated participant {prefix[1]}: "
            rf"its permissions do not allow publishing topic {topic}\. Not matching it\.")
        deadline = time.monotonic() + 10
        while not any(refusal.search(line) for line in arm.lines) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert any(refusal.search(line) for line in arm.lines), arm.log()
        # authenticated (it was refused a writer, not the domain), and nothing of it taken up
        assert not any(prefix[1] in line and "not allowed to join" in line for line in arm.lines)
        assert node_lines_after_up(arm) == [], arm.log()
        # the control: the same publisher, its local checks skipped, in the selector's enclave
        ok = subprocess.run(cmd + ["30", "--skip-local-checks", "--ros-args",
                                   "-r", "__node:=wrt_selector", "-e", "/wrt/wrt_selector"],
                            cwd=ROOT, env=secured_env(dds_domain, keystore),
                            capture_output=True, text=True, timeout=60)
        assert ok.returncode == 0, ok.stderr
        assert "local checks skipped" in ok.stderr, ok.stderr
        deadline = time.monotonic() + 10
        while not node_lines_after_up(arm) and time.monotonic() < deadline:
            time.sleep(0.2)
        taken = node_lines_after_up(arm)
        assert taken and all("refused /wrt/trajectory_command (command 90" in line
                             for line in taken), arm.log()
        assert sum("Access control refuses remote DataWriter" in line for line in arm.lines) == 1
    finally:
        assert arm.stop() == 0


def test_a_node_of_another_keystores_ca_is_not_admitted(dds_domain, keystore, tmp_path):
    """A publisher whose enclave (the selector's, valid in itself) comes from another keystore,
    i.e. another CA, starts secured but is not admitted: the arm takes up none of its commands.
    (The same publisher with the arm's keystore is heard: the permissions test's control.)"""
    other = tmp_path / "other-keystore"
    r = subprocess.run([KEYSTORE, "--domain", str(dds_domain), other], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert (other / "public/ca.cert.pem").read_bytes() != (keystore / "public/ca.cert.pem").read_bytes()
    arm = NodeProcess(exe("WRT_SIM_ARM", "sim_arm") + [*SIM_ARM_ARGS, "-e", ARM],
                      secured_env(dds_domain, keystore))
    try:
        arm.wait_ready(UP, 60)
        cmd = exe("WRT_COMMAND_PUBLISHER", "command_publisher", kind="example")
        pub = subprocess.run(cmd + ["30", "--ros-args", "-r", "__node:=wrt_selector",
                                    "-e", "/wrt/wrt_selector"], cwd=ROOT,
                             env=secured_env(dds_domain, other), capture_output=True, text=True,
                             timeout=60)
        assert pub.returncode == 0, pub.stderr
        assert "publishing 30 commands" in pub.stderr
        time.sleep(2.0)
        assert after_up(arm) == [], arm.log()
    finally:
        assert arm.stop() == 0


def test_a_secured_episode_succeeds_and_is_recorded_in_the_recorders_enclave(
    dds_domain, coarse_params, tmp_path
):
    """launch-scripts/episode --secure: the four nodes in their enclaves, Enforce. The watcher of
    the unsecured episode test cannot be used (rclpy is unsecured): the outcome is the
    selector's, and the bag shows what the recorder, in its own enclave, received."""
    record, ks = tmp_path / "run", tmp_path / "ks"
    proc = subprocess.run(
        [str(ROOT / "launch-scripts/episode"), "--object", OBJECT, "--seed", str(SEED),
         "--level", "1", "--params-file", str(coarse_params), "--record", str(record),
         "--keystore", str(ks), "--debug"],
        cwd=ROOT, env=dict(os.environ, ROS_DOMAIN_ID=str(dds_domain)), capture_output=True,
        text=True, timeout=EPISODE_DEADLINE,
    )
    assert proc.returncode == 0, f"{proc.stdout}\n{proc.stderr}"
    assert proc.stdout.strip().splitlines()[-2:] == ["outcome: success", f"recorded: {record}/bag"]
    assert f"secured: SROS2 keystore {ks}" in proc.stderr
    for node in ["sim_arm", "belief_estimator", "wrt_selector", "bag_recorder"]:
        assert (ks / f"enclaves/wrt/{node}/permissions.p7s").is_file()
        log = (record / f"logs/{node}.err").read_text()
        assert "UNSECURED" not in log and "SROS2" not in log, log
    meta = yaml.safe_load((record / "bag/metadata.yaml").read_text())
    topics = {
        t["topic_metadata"]["name"]: t["message_count"]
        for t in meta["rosbag2_bagfile_information"]["topics_with_message_count"]
    }
    attempts = proc.stdout.count("attempt ")
    assert attempts >= 1, proc.stdout
    assert topics.get("/wrt/trajectory_command") == attempts, topics
    assert topics.get("/wrt/contact_observation", 0) >= attempts, topics
    assert topics.get("/wrt/belief", 0) >= 1 and topics.get("/wam/joint_states", 0) > 0, topics


@pytest.mark.parametrize("maker", ["sros2", "sros2, completed by launch-scripts/keystore"])
def test_a_secured_episode_succeeds_in_a_keystore_made_by_sros2(
    dds_domain, coarse_params, tmp_path, maker
):
    """A keystore made by sros2 0.13.0's own code, as `ros2 security create_keystore DIR` and
    `create_enclave DIR /wrt/<node>` for each node make it (every enclave granted every topic),
    used as it is (episode --keep-keystore); or one where sros2 made only an enclave /talker,
    completed with the node set's enclaves by launch-scripts/keystore, which leaves what sros2
    made as it was. The three nodes run Enforce in their enclaves and the episode succeeds; an
    unsecured rclpy participant spinning (and commanding) through it sees none of it."""
    ks = tmp_path / "ks"
    ros2_security("create_keystore", ks, domain=dds_domain)
    enclaves = ENCLAVES if maker == "sros2" else ["/talker"]
    for e in enclaves:
        ros2_security("create_enclave", ks, e, domain=dds_domain)
    keep = ["--keep-keystore"] if maker == "sros2" else []
    sros2_made = {p: p.read_bytes() for p in ks.rglob("*") if p.is_file()}
    intruder = Intruder(dds_domain)
    try:
        episode = subprocess.Popen(
            [str(ROOT / "launch-scripts/episode"), "--object", OBJECT, "--seed", str(SEED),
             "--level", "1", "--params-file", str(coarse_params), "--keystore", str(ks), *keep,
             "--debug"],
            cwd=ROOT, env=dict(os.environ, ROS_DOMAIN_ID=str(dds_domain)),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )
        try:
            deadline = time.monotonic() + EPISODE_DEADLINE
            while episode.poll() is None:
                assert time.monotonic() < deadline, "the episode did not end"
                intruder.attack(0.2)
        finally:
            if episode.poll() is None:
                episode.terminate()
            out, err = episode.communicate()
        assert intruder.joints == [] and intruder.beliefs == []
        assert intruder.node.count_publishers("/wam/joint_states") == 0
    finally:
        intruder.close()
    assert episode.returncode == 0, f"{out}\n{err}"
    assert out.strip().splitlines()[-1] == "outcome: success", out
    assert f"secured: SROS2 keystore {ks}" in err
    logs = Path(re.search(r"logs in (\S+)", err).group(1))
    for node in ["sim_arm", "belief_estimator", "wrt_selector"]:
        log = (logs / f"{node}.err").read_text()
        assert "UNSECURED" not in log and "SROS2" not in log, log
    shutil.rmtree(logs)
    if maker == "sros2":
        assert "kept as it is (--keep-keystore)" in err
        assert {p: p.read_bytes() for p in ks.rglob("*") if p.is_file()} == sros2_made
    else:
        # sros2's CA, governance and enclave kept, byte for byte; the set's enclaves added
        assert {p: p.read_bytes() for p in sros2_made} == sros2_made
        for e in ENCLAVES:
            assert (ks / f"enclaves{e}/permissions.p7s").is_file()


@pytest.mark.parametrize("args, message", [
    (["--keep-keystore"], "--keep-keystore needs --keystore DIR"),
    (["--keystore", "no-such-dir", "--keep-keystore"],
     "--keep-keystore: the keystore 'no-such-dir' is not a folder"),
])
def test_episode_keep_keystore_usage_errors_are_named(tmp_path, args, message):
    r = subprocess.run([str(ROOT / "launch-scripts/episode"), *args], capture_output=True,
                       text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr, r.stderr
    assert not (tmp_path / "no-such-dir").exists()


# The full graph under security: rclpy cannot watch it (no security in the wheels), so the Rust
# `graph_watcher` does, in its own enclave; the order and the graph are discovery_stress.py's.
GRAPH_ORDER = ["graph_watcher", *stress.SECURED_NODES]
# A bound, not a tuning: secured starts of the four debug nodes took 9 to 35 s to the full graph
# on two cores at a load of 10 to 25, and some more than 60 s (docs/security.md).
GRAPH_DEADLINE = 90.0
INCOMPLETE = "the graph an episode needs is incomplete after match_timeout"
COMPLETE = "the graph an episode needs is complete"


def logs_of(folder):
    return "\n".join(f"--- {f.name}\n{f.read_text()[-3000:]}" for f in sorted(folder.glob("*.log")))


def test_secured_discovery_completes_to_the_full_graph(dds_domain, keystore, tmp_path):
    """The four nodes and the watcher, all secured and started together, the watcher first (the
    order of issue 12's race): the watcher sees every node with each of its topics and
    services, announced by that node; the selector, if its match_timeout passed first, says
    later that the graph is complete."""
    def selector():
        return (tmp_path / "wrt_selector.log").read_text()

    def selector_says_complete_if_it_warned():
        # its own view lags the watcher's by up to its one-second recheck and its own discovery
        return INCOMPLETE not in selector() or COMPLETE in selector()

    rec = stress.one_graph_run(GRAPH_ORDER, [0.0] * len(GRAPH_ORDER), GRAPH_DEADLINE, "debug",
                               tmp_path, keystore=keystore, domain=dds_domain,
                               then=selector_says_complete_if_it_warned)
    assert rec["ok"], f"{rec}\n{logs_of(tmp_path)}"
    log = selector()
    assert "SROS2" not in log and "UNSECURED" not in log, log
    assert rec["then"], log
    if INCOMPLETE in log:
        assert log.index(COMPLETE) > log.index(INCOMPLETE), log


def test_a_node_not_admitted_is_named_by_the_selector_and_the_watcher(dds_domain, keystore,
                                                                       tmp_path):
    """sim_arm with a valid enclave of another keystore (another CA) starts secured but is not
    admitted. The graph is partial, and not silently: within its match_timeout the selector
    warns naming the missing node, and never says the graph is complete; the watcher (of this
    keystore) names it too."""
    other = tmp_path / "other-keystore"
    r = subprocess.run([KEYSTORE, "--domain", str(dds_domain), other], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    env = secured_env(dds_domain, keystore)
    arm = NodeProcess(exe("WRT_SIM_ARM", "sim_arm") + [*SIM_ARM_ARGS, "-e", ARM],
                      secured_env(dds_domain, other))
    est = NodeProcess(exe("WRT_BELIEF_ESTIMATOR", "belief_estimator")
                      + [*ESTIMATOR_ARGS, "-p", "model:=probe", "-e", "/wrt/belief_estimator"],
                      env)
    sel = NodeProcess(exe("WRT_SELECTOR", "wrt_selector")
                      + ["--ros-args", "--params-file", "config/wrt_selector.yaml",
                         "-p", "match_timeout:=5.0", "-e", "/wrt/wrt_selector"], env)
    try:
        arm.wait_ready(UP, 60)
        sel.wait_ready("wrt_selector /wrt_selector up", 60)
        up = time.monotonic()
        sel.wait_ready(INCOMPLETE, 30)
        # the warning comes at match_timeout (5 s) after start, not at some later moment
        assert time.monotonic() - up < 5.0 + 5.0, sel.log()
        warning = next(line for line in sel.lines if INCOMPLETE in line)
        assert "[WARN]" in warning and "missing node sim_arm" in warning, warning
        watcher = subprocess.run(
            [stress.executable("graph_watcher", "debug"), "20", "sim_arm", "belief_estimator",
             "wrt_selector", "--ros-args", "-e", "/wrt/graph_watcher"],
            cwd=ROOT, env=env, capture_output=True, text=True, timeout=60)
        assert watcher.returncode == 1, watcher.stdout + watcher.stderr
        report = json.loads(watcher.stdout.strip().splitlines()[-1])
        assert report["full_graph"] is False and "node sim_arm" in report["missing"], report
        assert COMPLETE not in sel.log(1000), sel.log()
        assert arm.proc.poll() is None and sel.proc.poll() is None
    finally:
        for p in (sel, est, arm):
            p.stop()
