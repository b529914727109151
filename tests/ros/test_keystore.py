"""launch-scripts/keystore: an SROS2-layout keystore for the node set, its documents signed, its
grants those of the endpoint tables (docs/qos.md), made idempotently; over a keystore made by
sros2 itself (tests/ros/sros2_keystore.py), what sros2 made is kept. No DDS is opened."""

import os
import subprocess
import xml.etree.ElementTree as ET
from datetime import datetime, timezone
from pathlib import Path

import pytest
from conftest import ROOT
from sros2_keystore import ros2_security

KEYSTORE = str(ROOT / "launch-scripts" / "keystore")
ENCLAVES = ["/wrt/sim_arm", "/wrt/belief_estimator", "/wrt/wrt_selector", "/wrt/bag_recorder",
            "/wrt/graph_watcher"]
# `ros2 security create_keystore` / `create_enclave` file names (sros2 keystore/_keystore.py,
# _enclave.py).
KEYSTORE_FILES = [
    "public/ca.cert.pem",
    "public/identity_ca.cert.pem",
    "public/permissions_ca.cert.pem",
    "private/ca.key.pem",
    "private/identity_ca.key.pem",
    "private/permissions_ca.key.pem",
    "enclaves/governance.xml",
    "enclaves/governance.p7s",
]
ENCLAVE_FILES = [
    "cert.pem",
    "key.pem",
    "permissions.xml",
    "permissions.p7s",
    "identity_ca.cert.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
]


def keystore(*args, domain="0"):
    env = dict(os.environ, ROS_DOMAIN_ID=domain)
    return subprocess.run([KEYSTORE, *map(str, args)], capture_output=True, text=True,
                          timeout=300, env=env, cwd=ROOT)


def openssl(*args, input=None):
    return subprocess.run(["openssl", *map(str, args)], capture_output=True, text=True,
                          input=input)


def made(stdout):
    return sorted(line.split()[1] for line in stdout.splitlines() if line.startswith("made "))


def snapshot(d):
    out = {}
    for p in sorted(d.rglob("*")):
        rel = str(p.relative_to(d))
        out[rel] = ("link", os.readlink(p)) if p.is_symlink() else (
            ("dir",) if p.is_dir() else ("file", p.read_bytes()))
    return out


def signed_content(p7s, ca):
    """The document signed in p7s, when the signature verifies against ca; else None."""
    r = openssl("smime", "-verify", "-in", p7s, "-CAfile", ca, "-text")
    return r.stdout.replace("\r\n", "\n") if r.returncode == 0 else None


def grant(xml_text):
    root = ET.fromstring(xml_text)
    g = root.find("permissions/grant")
    rules = g.findall("allow_rule")
    assert len(rules) == 1
    return {
        "name": g.get("name"),
        "subject": g.findtext("subject_name"),
        "not_before": g.findtext("validity/not_before"),
        "not_after": g.findtext("validity/not_after"),
        "domains": [e.text for e in rules[0].findall("domains/id")],
        "publish": [t.text for t in rules[0].findall("publish/topics/topic")],
        "subscribe": [t.text for t in rules[0].findall("subscribe/topics/topic")],
        "default": g.findtext("default"),
    }


def qos_rows():
    """(node, name, kind) of each row of docs/qos.md's table (generated from the tables)."""
    rows = []
    for line in (ROOT / "docs" / "qos.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[1].startswith("`"):
            rows.append((cells[0], cells[1].strip("`"), cells[2]))
    assert rows
    return rows


def cert_date(cert, which):
    text = openssl("x509", "-noout", which, "-in", cert).stdout.strip().split("=", 1)[1]
    t = datetime.strptime(text, "%b %d %H:%M:%S %Y %Z").replace(tzinfo=timezone.utc)
    return t.strftime("%Y-%m-%dT%H:%M:%S")


def test_sros2_layout_signed_and_idempotent(tmp_path):
    ks = tmp_path / "keystore"
    first = keystore(ks)
    assert first.returncode == 0, first.stderr
    want = KEYSTORE_FILES + [f"enclaves{e}/{f}" for e in ENCLAVES for f in ENCLAVE_FILES]
    assert made(first.stdout) == sorted(want), first.stdout
    for f in want:
        assert (ks / f).is_file(), f
    # one CA, as sros2 makes it, under the identity and permissions names too
    ca = (ks / "public/ca.cert.pem").read_bytes()
    for f in ["public/identity_ca.cert.pem", "public/permissions_ca.cert.pem"]:
        assert (ks / f).is_symlink() and (ks / f).read_bytes() == ca
    assert "CA:TRUE" in openssl("x509", "-noout", "-text", "-in", ks / "public/ca.cert.pem").stdout
    assert (ks / "private").stat().st_mode & 0o077 == 0
    ca_path = ks / "public/permissions_ca.cert.pem"
    gov = signed_content(ks / "enclaves/governance.p7s", ca_path)
    assert gov == (ks / "enclaves/governance.xml").read_text()
    for e in ENCLAVES:
        d = ks / ("enclaves" + e)
        assert os.readlink(d / "governance.p7s") == "../../governance.p7s"
        assert os.readlink(d / "identity_ca.cert.pem") == "../../../public/identity_ca.cert.pem"
        r = openssl("verify", "-CAfile", d / "identity_ca.cert.pem", d / "cert.pem")
        assert r.returncode == 0, r.stderr
        subject = openssl("x509", "-noout", "-subject", "-nameopt", "RFC2253", "-in", d / "cert.pem")
        assert subject.stdout.strip() == f"subject=CN={e}"
        key = openssl("pkey", "-in", d / "key.pem", "-noout", "-text").stdout
        assert "prime256v1" in key or "P-256" in key
        assert (d / "key.pem").stat().st_mode & 0o077 == 0
        assert openssl("pkey", "-in", d / "key.pem", "-pubout").stdout == \
            openssl("x509", "-noout", "-pubkey", "-in", d / "cert.pem").stdout
        assert signed_content(d / "permissions.p7s", d / "permissions_ca.cert.pem") == \
            (d / "permissions.xml").read_text()
        g = grant((d / "permissions.xml").read_text())
        assert g["name"] == e and g["subject"] == f"CN={e}" and g["default"] == "DENY"
        assert g["domains"] == ["0"]
        assert g["not_before"] == cert_date(d / "cert.pem", "-startdate")
        assert g["not_after"] == cert_date(d / "cert.pem", "-enddate")

    before = snapshot(ks)
    second = keystore(ks)
    assert second.returncode == 0, second.stderr
    assert made(second.stdout) == [], second.stdout
    assert ": 0 made," in second.stdout
    assert snapshot(ks) == before


def test_governance_encrypts_and_admits_only_authenticated_participants(tmp_path):
    r = keystore(tmp_path, domain="17")
    assert r.returncode == 0, r.stderr
    root = ET.parse(tmp_path / "enclaves/governance.xml").getroot()
    rule = root.find("domain_access_rules/domain_rule")
    assert [e.text for e in rule.findall("domains/id")] == ["17"]
    assert rule.findtext("allow_unauthenticated_participants") == "false"
    assert rule.findtext("enable_join_access_control") == "true"
    assert rule.findtext("discovery_protection_kind") == "ENCRYPT"
    assert rule.findtext("liveliness_protection_kind") == "ENCRYPT"
    topics = rule.findall("topic_access_rules/topic_rule")
    assert [t.findtext("topic_expression") for t in topics] == ["*"]
    for tag in ["metadata_protection_kind", "data_protection_kind"]:
        assert topics[0].findtext(tag) == "ENCRYPT"
    for tag in ["enable_read_access_control", "enable_write_access_control",
                "enable_discovery_protection"]:
        assert topics[0].findtext(tag) == "true"
    for e in ENCLAVES:
        assert grant((tmp_path / ("enclaves" + e) / "permissions.xml").read_text())["domains"] == ["17"]


def test_grants_are_the_endpoint_tables(tmp_path):
    r = keystore(tmp_path)
    assert r.returncode == 0, r.stderr
    rows = qos_rows()
    for node in ["sim_arm", "belief_estimator", "wrt_selector"]:
        g = grant((tmp_path / f"enclaves/wrt/{node}/permissions.xml").read_text())
        own = [(n, k) for (row_node, n, k) in rows if row_node in (node, "every node")]
        for name, kind in own:
            name = name.replace("~", f"/{node}")
            if kind == "publisher":
                assert f"rt{name}" in g["publish"], (node, name)
            elif kind == "subscription":
                assert f"rt{name}" in g["subscribe"], (node, name)
            elif kind == "server":
                assert f"rq{name}Request" in g["subscribe"] and f"rr{name}Reply" in g["publish"]
            elif kind == "client":
                assert f"rq{name}Request" in g["publish"] and f"rr{name}Reply" in g["subscribe"]
            elif kind == "action server":
                assert f"rq{name}/_action/send_goalRequest" in g["subscribe"]
                assert f"rt{name}/_action/status" in g["publish"]
        # nothing beyond them: every granted topic comes from a row (or is the node list)
        allowed = {f"rt{n.replace('~', f'/{node}')}" for n, _ in own}
        for t in g["publish"] + g["subscribe"]:
            if t.startswith("rt") and "/_action/" not in t:
                assert t in allowed, (node, t)
        assert "ros_discovery_info" in g["publish"] and "ros_discovery_info" in g["subscribe"]
    est = grant((tmp_path / "enclaves/wrt/belief_estimator/permissions.xml").read_text())
    assert "rt/wrt/trajectory_command" in est["subscribe"]
    assert "rt/wrt/trajectory_command" not in est["publish"]
    rec = grant((tmp_path / "enclaves/wrt/bag_recorder/permissions.xml").read_text())
    published = {f"rt{n}" for (node, n, k) in rows
                 if k == "publisher" and node not in ("every node", "bag_recorder")}
    assert published <= set(rec["subscribe"])
    # of the set's topics it writes only its own /diagnostics
    assert published & set(rec["publish"]) == {"rt/diagnostics"}
    # the graph_watcher tool only watches: what every node has, and none of the set's topics
    watcher = grant((tmp_path / "enclaves/wrt/graph_watcher/permissions.xml").read_text())
    every = {f"rt{n}" for (node, n, k) in rows if node == "every node" and k == "publisher"}
    assert every <= set(watcher["publish"]), watcher
    assert "ros_discovery_info" in watcher["subscribe"]
    assert not published & set(watcher["publish"] + watcher["subscribe"]), watcher


def test_stale_documents_and_foreign_certificates_are_made_again(tmp_path):
    assert keystore(tmp_path).returncode == 0
    est = tmp_path / "enclaves/wrt/belief_estimator"
    # a widened grant, and a certificate from some other CA
    xml = (est / "permissions.xml").read_text()
    (est / "permissions.xml").write_text(
        xml.replace("<subscribe>", "<publish><topics><topic>*</topic></topics></publish><subscribe>", 1))
    arm = tmp_path / "enclaves/wrt/sim_arm"
    arm_xml = (arm / "permissions.xml").read_text()
    other = tmp_path / "other"
    other.mkdir()
    assert openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes",
                   "-keyout", other / "key.pem", "-out", arm / "cert.pem", "-days", "30",
                   "-subj", "/CN=other").returncode == 0
    # the signed document of the recorder, widened the same way: its signature fails
    rec = tmp_path / "enclaves/wrt/bag_recorder/permissions.p7s"
    rec.write_text(rec.read_text().replace("<subscribe>", "<publish><topics><topic>*</topic></topics></publish><subscribe>", 1))
    assert signed_content(rec, tmp_path / "public/ca.cert.pem") is None
    r = keystore(tmp_path)
    assert r.returncode == 0, r.stderr
    # The estimator's signed document is still the table's: only its copy in clear is made again.
    want = [
        "enclaves/wrt/belief_estimator/permissions.xml",
        "enclaves/wrt/bag_recorder/permissions.p7s",
        "enclaves/wrt/sim_arm/key.pem",
        "enclaves/wrt/sim_arm/cert.pem",
    ]
    # The new certificate's dates are the grant's validity: a new document (and signature)
    # unless it was made in the same second as the first.
    if (arm / "permissions.xml").read_text() != arm_xml:
        want += ["enclaves/wrt/sim_arm/permissions.xml", "enclaves/wrt/sim_arm/permissions.p7s"]
    assert made(r.stdout) == sorted(want), r.stdout
    g = grant((arm / "permissions.xml").read_text())
    assert g["not_before"] == cert_date(arm / "cert.pem", "-startdate")
    for d in [arm, est, rec.parent]:
        assert signed_content(d / "permissions.p7s", tmp_path / "public/ca.cert.pem") == \
            (d / "permissions.xml").read_text()
    assert "<topic>*</topic>" not in (est / "permissions.xml").read_text()
    assert openssl("verify", "-CAfile", tmp_path / "public/ca.cert.pem", arm / "cert.pem").returncode == 0


def test_an_existing_keystore_with_two_cas_is_kept(tmp_path):
    """A keystore whose identity and permissions CAs differ (sros2 accepts such CAs): the script
    keeps them and signs with each its own part."""
    for d in ["public", "private"]:
        (tmp_path / d).mkdir()
    for ca in ["identity_ca", "permissions_ca"]:
        assert openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256",
                       "-nodes", "-keyout", tmp_path / f"private/{ca}.key.pem",
                       "-out", tmp_path / f"public/{ca}.cert.pem", "-days", "365",
                       "-subj", f"/CN={ca}", "-addext", "basicConstraints=critical,CA:TRUE"
                       ).returncode == 0
    cas = {p: (tmp_path / p).read_bytes() for p in KEYSTORE_FILES if "/ca." not in p and "enclaves" not in p}
    r = keystore(tmp_path)
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "public/ca.cert.pem").exists()
    assert {p: (tmp_path / p).read_bytes() for p in cas} == cas
    ident, perm = tmp_path / "public/identity_ca.cert.pem", tmp_path / "public/permissions_ca.cert.pem"
    arm = tmp_path / "enclaves/wrt/sim_arm"
    assert openssl("verify", "-CAfile", ident, arm / "cert.pem").returncode == 0
    assert openssl("verify", "-CAfile", perm, arm / "cert.pem").returncode != 0
    assert signed_content(arm / "permissions.p7s", perm) is not None
    assert signed_content(arm / "permissions.p7s", ident) is None
    assert signed_content(tmp_path / "enclaves/governance.p7s", perm) is not None


def test_governance_is_sros2s_byte_for_byte_so_an_sros2_keystore_keeps_its_own(tmp_path):
    """The bug: the script's governance.xml said what sros2's says but not in its bytes (an XML
    declaration, other indentation), so over a keystore made by `ros2 security create_keystore`
    it replaced sros2's governance and signed it again."""
    ours, theirs = tmp_path / "ours", tmp_path / "sros2"
    assert keystore("--domain", "17", ours).returncode == 0
    ros2_security("create_keystore", theirs, domain=17)
    assert (ours / "enclaves/governance.xml").read_bytes() == \
        (theirs / "enclaves/governance.xml").read_bytes()


def test_an_sros2_keystore_is_kept_and_gets_the_node_sets_enclaves(tmp_path):
    """`ros2 security create_keystore` and `create_enclave` for /talker (not of the set) and
    /wrt/sim_arm (of the set, with sros2's grant of everything): the script keeps every file
    sros2 made, except /wrt/sim_arm's permissions, narrowed to the tables' grant (its key and
    certificate are kept); it adds the other three enclaves, signed by sros2's CA."""
    ros2_security("create_keystore", tmp_path, domain=0)
    for e in ["/talker", "/wrt/sim_arm"]:
        ros2_security("create_enclave", tmp_path, e, domain=0)
    arm = tmp_path / "enclaves/wrt/sim_arm"
    assert "<topic>rt/*</topic>" in (arm / "permissions.xml").read_text()
    before = snapshot(tmp_path)
    r = keystore(tmp_path)
    assert r.returncode == 0, r.stderr
    narrowed = [f"enclaves/wrt/sim_arm/{f}" for f in ["permissions.xml", "permissions.p7s"]]
    added = [f"enclaves{e}/{f}" for e in ENCLAVES if e != "/wrt/sim_arm" for f in ENCLAVE_FILES]
    assert made(r.stdout) == sorted(narrowed + added), r.stdout
    after = snapshot(tmp_path)
    assert {k: after.get(k) for k in before if k not in narrowed} == \
        {k: v for k, v in before.items() if k not in narrowed}
    assert "<topic>rt/*</topic>" not in (arm / "permissions.xml").read_text()
    ca = tmp_path / "public/ca.cert.pem"
    for e in ENCLAVES:
        d = tmp_path / ("enclaves" + e)
        assert openssl("verify", "-CAfile", ca, d / "cert.pem").returncode == 0, e
        assert signed_content(d / "permissions.p7s", ca) == (d / "permissions.xml").read_text()
        assert grant((d / "permissions.xml").read_text())["not_after"] == \
            cert_date(d / "cert.pem", "-enddate")
    again = keystore(tmp_path)
    assert again.returncode == 0 and made(again.stdout) == [], again.stdout
    assert snapshot(tmp_path) == after


@pytest.mark.parametrize("args, message", [
    ([], "no keystore DIR given"),
    (["--domain", "233", "x"], "--domain '233' is not an integer in 0..=232"),
    (["--domain", "one", "x"], "--domain 'one' is not an integer"),
    (["a", "b"], "one DIR only"),
    (["--bogus", "x"], "unexpected '--bogus'"),
])
def test_usage_errors_are_named(tmp_path, args, message):
    r = subprocess.run([KEYSTORE, *args], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr, r.stderr
    assert not (tmp_path / "x").exists()
