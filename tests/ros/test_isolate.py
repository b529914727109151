"""launch-scripts/isolate: a loopback-only namespace, deleted afterwards whatever happens."""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from conftest import ROOT

ISOLATE = str(ROOT / "launch-scripts" / "isolate")


def netns_names():
    out = subprocess.run(["ip", "netns", "list"], check=True, capture_output=True, text=True)
    return {line.split()[0] for line in out.stdout.splitlines() if line.strip()}


def run(*args, **kw):
    return subprocess.run([ISOLATE, *args], capture_output=True, text=True, timeout=30, **kw)


def test_only_loopback_with_multicast_and_the_given_domain():
    r = run("--domain", "42", "--", "sh", "-c",
            "ip -o link; ip route show table all; echo domain=$ROS_DOMAIN_ID ns=$WRT_NETNS")
    assert r.returncode == 0, r.stderr
    links = [line for line in r.stdout.splitlines() if ": <" in line]
    assert len(links) == 1 and links[0].split(": ")[1] == "lo"
    flags = links[0].split("<")[1].split(">")[0].split(",")
    assert "UP" in flags and "MULTICAST" in flags
    assert "224.0.0.0/4 dev lo" in r.stdout
    assert "domain=42" in r.stdout
    assert "ns=wrt-" in r.stdout


def test_random_domain_is_a_valid_one():
    r = run("--", "sh", "-c", "echo $ROS_DOMAIN_ID")
    assert r.returncode == 0
    assert 1 <= int(r.stdout) <= 101


def test_exit_code_propagates_and_the_namespace_goes():
    r = run("--name", "wrt-test-exit", "--", "sh", "-c", "exit 7")
    assert r.returncode == 7
    assert "wrt-test-exit" not in netns_names()


def test_namespace_goes_on_sigterm():
    p = subprocess.Popen([ISOLATE, "--name", "wrt-test-term", "--", "sleep", "30"])
    deadline = time.monotonic() + 10
    while "wrt-test-term" not in netns_names():
        assert time.monotonic() < deadline, "namespace never appeared"
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=10) == 143
    assert "wrt-test-term" not in netns_names()


@pytest.mark.parametrize(
    "args,message",
    [
        (["--domain", "abc", "--", "true"], "not a valid ROS_DOMAIN_ID"),
        (["--domain", "150", "--", "true"], "not a valid ROS_DOMAIN_ID"),
        (["--name", "bad/name", "--", "true"], "--name"),
        (["--", ], "no command"),
        (["true"], "unexpected 'true'"),
        (["--domain"], "needs a value"),
    ],
)
def test_bad_arguments_are_refused(args, message):
    r = run(*args)
    assert r.returncode == 2
    assert message in r.stderr


def test_refuses_to_run_without_root():
    # The unprivileged user may not be able to enter the checkout (a clone in root's home, or
    # under `mktemp -d`, is 0700; so is pytest's tmp_path): it runs a copy from a folder anyone
    # can enter, from /.
    with tempfile.TemporaryDirectory(prefix="wrt-isolate-") as shared:
        os.chmod(shared, 0o755)
        script = Path(shared) / "isolate"
        shutil.copy(ISOLATE, script)
        script.chmod(0o755)
        unprivileged = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
        r = subprocess.run([*unprivileged, "test", "-x", str(script)], cwd="/", timeout=30)
        assert r.returncode == 0, f"uid 65534 cannot run {script}: the refusal would go untested"
        r = subprocess.run(
            [*unprivileged, str(script), "--", "true"],
            cwd="/", capture_output=True, text=True, timeout=30,
        )
    assert r.returncode == 1, r.stderr
    assert "must run as root" in r.stderr


def test_the_isolation_tests_pass_in_a_checkout_others_cannot_enter():
    # As a clone in root's home or under `mktemp -d`: a 0700 folder. Runs this file's other
    # tests from a copy of the files they use there.
    private = Path(tempfile.mkdtemp(prefix="wrt-private-"))
    try:
        assert private.stat().st_mode & 0o077 == 0
        for rel in ["launch-scripts/isolate", "tests/ros/conftest.py", "tests/ros/pytest.ini",
                    "tests/ros/test_isolate.py"]:
            (private / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, private / rel)
        r = subprocess.run(
            [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-v",
             "-k", "not in_a_checkout_others_cannot_enter",
             str(private / "tests/ros/test_isolate.py")],
            cwd=private, capture_output=True, text=True, timeout=120,
        )
        assert r.returncode == 0, r.stdout + r.stderr
        assert "test_refuses_to_run_without_root PASSED" in r.stdout, r.stdout
    finally:
        shutil.rmtree(private)


def test_runs_isolated_itself():
    # The suite runs through tests/ros/run, inside isolate: only loopback is visible here.
    assert os.environ.get("WRT_NETNS")
    links = os.listdir("/sys/class/net")
    assert links == ["lo"]


def test_stdin_reaches_the_command():
    r = run("--", "cat", input="through\n")
    assert r.returncode == 0 and r.stdout == "through\n"


def test_a_command_that_cannot_start_fails_and_cleans_up():
    r = run("--name", "wrt-test-nocmd", "--", "/nonexistent/command")
    assert r.returncode != 0
    assert "wrt-test-nocmd" not in netns_names()
