"""Byte-exact CDR between the Rust types (wrt_msgs crate) and rclpy on Fast DDS.

For every type and value: the Rust bytes equal plain CDR written from rclpy's own description of
the type; rclpy's serialize_message gives the same bytes except where Fast DDS leaves alignment
padding uninitialised (and possibly a few bytes of slack after the data); rclpy decodes the Rust
bytes to the value built in Python; and Rust decodes rclpy's bytes back to its own.
"""

import math
from pathlib import Path

import pytest
from builtin_interfaces.msg import Duration, Time
from conftest import ROOT, canonical_cdr, message_class, rust_decode, sample
from geometry_msgs.msg import Point, Pose, Pose2D, PoseWithCovarianceStamped, Quaternion, Vector3
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray
from wrt_msgs.msg import Belief, BeliefGrid, ContactObservation, ExecutionStatus, TrajectoryCommand

ARM = [f"wam_j{i}" for i in range(1, 8)]


def header(sec, frame):
    return Header(stamp=Time(sec=sec, nanosec=250_000_000), frame_id=frame)


# The same values as `examples()` in msgs/examples/cdr_dump.rs.
def examples():
    contact = ContactObservation(
        header=header(12, "wam_base"),
        command_id=42,
        outcome=ContactObservation.OUTCOME_CONTACT,
        waypoint_index=3,
        joint_names=ARM,
        joint_positions=[0.1, -0.2, 0.3, 1.5, -0.5, 0.25, 0.0],
        sensor_names=["f1_tip", "f2_tip", "f3_tip", "palm"],
        touched=[True, False, False, False],
        forces=[2.5, 0.0, 0.0, 0.0],
        finger_angles=[],
    )

    def point(t, sec):
        return JointTrajectoryPoint(
            positions=[t, -t, 0.5, 1.0 + t, 0.0, 0.75, -0.125],
            time_from_start=Duration(sec=sec, nanosec=500),
        )

    command = TrajectoryCommand(
        header=header(11, "table"),
        command_id=42,
        wrt_name="box_top_grasp",
        estimated_pose=Pose2D(x=0.55, y=-0.125, theta=0.3),
        trajectory=JointTrajectory(
            header=header(11, "wam_base"),
            joint_names=ARM,
            points=[point(0.0, 0), point(0.25, 2), point(0.5, 4)],
        ),
        guarded=True,
        close_hand=True,
    )
    belief = Belief(
        header=header(13, "table"),
        command_id=42,
        grid=BeliefGrid(
            origin=Pose2D(x=0.45, y=-0.2, theta=-0.4),
            x_step=0.01, y_step=0.01, theta_step=0.05,
            x_count=21, y_count=41, theta_count=17,
        ),
        most_likely_pose=Pose2D(x=0.55, y=-0.1, theta=0.0),
        most_likely_probability=0.5,
        entropy=1.0397207708399179,
        goal_probability=0.875,
        failed_probability=0.0,
        cell_indices=[7, 700, 14000],
        probabilities=[0.25, 0.5, 0.25],
    )
    status = ExecutionStatus(
        header=header(14, ""),
        mode=ExecutionStatus.MODE_INFORMATION,
        wrt_name="box_side_probe",
        command_id=43,
        information_gain=4.95,
        failure_probability=0.0625,
        attempt=2,
        done=False,
        success=False,
        ending="",
        detail="IG - c FP is the largest",
    )
    joints = JointState(
        header=header(15, ""),
        name=ARM,
        position=[0.0, 0.5, 0.0, 1.25, 0.0, -0.5, 0.0],
        velocity=[],
        effort=[0.5] * 7,
    )
    pose = PoseWithCovarianceStamped(header=header(16, "table"))
    pose.pose.pose.position = Point(x=0.55, y=-0.1, z=0.8)
    pose.pose.pose.orientation = Quaternion(x=0.0, y=0.0, z=0.25, w=0.96875)
    cov = [0.0] * 36
    cov[0], cov[7], cov[35] = 0.0001, 0.0004, 0.01
    pose.pose.covariance = cov

    def marker(i):
        return Marker(
            header=header(17, "table"),
            ns="belief",
            id=i,
            type=Marker.SPHERE_LIST,
            action=Marker.ADD,
            pose=Pose(),
            scale=Vector3(x=0.01, y=0.01, z=0.01),
            color=ColorRGBA(r=1.0, g=0.5, b=0.0, a=0.75),
            points=[Point(x=0.5, y=0.0, z=0.75), Point(x=0.5, y=0.01, z=0.75)],
            text="w*",
        )

    markers = MarkerArray(markers=[marker(3), marker(4)])
    return {
        "wrt_msgs/msg/ContactObservation": contact,
        "wrt_msgs/msg/TrajectoryCommand": command,
        "wrt_msgs/msg/Belief": belief,
        "wrt_msgs/msg/ExecutionStatus": status,
        "sensor_msgs/msg/JointState": joints,
        "geometry_msgs/msg/PoseWithCovarianceStamped": pose,
        "visualization_msgs/msg/MarkerArray": markers,
    }


def python_value(type_name, label):
    cls = message_class(type_name)
    if label == "sample":
        return sample(cls)
    if label == "default":
        return cls()
    return examples()[type_name]


# The parts rosidl makes of a .action (its services and feedback message wrap these).
ACTION_PARTS = ("Goal", "Result", "Feedback")


def test_dump_covers_every_type_and_example(rust_dump):
    types = {t for t, _ in rust_dump}
    assert {t for t, label in rust_dump if label == "sample"} == types
    assert {t for t, label in rust_dump if label == "default"} == types
    assert {t for t, label in rust_dump if label == "example"} == set(examples())
    own = {f"wrt_msgs/msg/{p.stem}" for p in (ROOT / "msgs" / "msg").glob("*.msg")} | {
        f"wrt_msgs/action/{p.stem}_{part}"
        for p in (ROOT / "msgs" / "action").glob("*.action")
        for part in ACTION_PARTS
    }
    std = {
        f"{p.parts[-3]}/msg/{p.stem}" for p in (ROOT / "msgs" / "std").glob("*/msg/*.msg")
    } | {
        f"{p.parts[-3]}/srv/{p.stem}_{half}"
        for p in (ROOT / "msgs" / "std").glob("*/srv/*.srv")
        for half in ("Request", "Response")
    }
    assert types == own | std
    for t in types:
        message_class(t)  # rclpy has every one


def cases():
    # Collected without the dump (it needs a build): the ids are checked against it above.
    own = sorted(p.stem for p in (ROOT / "msgs" / "msg").glob("*.msg"))
    std = sorted(
        f"{p.parts[-3]}/msg/{p.stem}" for p in (ROOT / "msgs" / "std").glob("*/msg/*.msg")
    ) + sorted(
        f"{p.parts[-3]}/srv/{p.stem}_{half}"
        for p in (ROOT / "msgs" / "std").glob("*/srv/*.srv")
        for half in ("Request", "Response")
    )
    actions = sorted(
        f"wrt_msgs/action/{p.stem}_{part}"
        for p in (ROOT / "msgs" / "action").glob("*.action")
        for part in ACTION_PARTS
    )
    names = [f"wrt_msgs/msg/{s}" for s in own] + actions + std
    out = [(t, label) for t in names for label in ("sample", "default")]
    return out + [(t, "example") for t in examples()]


@pytest.mark.parametrize("type_name,label", cases(), ids=lambda v: v)
def test_bytes_match_rclpy(rust_dump, type_name, label):
    rust = rust_dump[(type_name, label)]
    value = python_value(type_name, label)

    canonical, padding = canonical_cdr(value)
    assert rust == canonical, "Rust bytes differ from plain CDR of the rclpy value"

    fast = serialize_message(value)
    assert len(fast) >= len(rust)
    differing = [i for i in range(len(rust)) if fast[i] != rust[i] and i not in padding]
    assert differing == [], f"rclpy and Rust differ at data bytes {differing}"

    assert deserialize_message(rust, type(value)) == value
    assert rust_decode(type_name, fast) == rust


def test_decoded_fields_carry_the_values(rust_dump):
    c = deserialize_message(rust_dump[("wrt_msgs/msg/ContactObservation", "example")],
                            ContactObservation)
    assert c.outcome == ContactObservation.OUTCOME_CONTACT == 0
    assert c.header.frame_id == "wam_base" and c.header.stamp.nanosec == 250_000_000
    assert list(c.touched) == [True, False, False, False]
    assert list(c.forces) == [2.5, 0.0, 0.0, 0.0]
    assert list(c.joint_names) == ARM and c.joint_positions[3] == 1.5
    assert list(c.finger_angles) == []

    t = deserialize_message(rust_dump[("wrt_msgs/msg/TrajectoryCommand", "example")],
                            TrajectoryCommand)
    assert t.wrt_name == "box_top_grasp" and t.guarded and t.close_hand
    assert (t.estimated_pose.x, t.estimated_pose.y, t.estimated_pose.theta) == (0.55, -0.125, 0.3)
    assert [p.time_from_start.sec for p in t.trajectory.points] == [0, 2, 4]
    assert t.trajectory.points[1].positions[3] == 1.25

    b = deserialize_message(rust_dump[("wrt_msgs/msg/Belief", "example")], Belief)
    assert list(b.cell_indices) == [7, 700, 14000]
    assert math.isclose(sum(b.probabilities), 1.0)
    assert (b.grid.x_count, b.grid.y_count, b.grid.theta_count) == (21, 41, 17)

    q = deserialize_message(rust_dump[("geometry_msgs/msg/Quaternion", "default")], Quaternion)
    assert q.w == 1.0  # the .msg default survives on both sides

    m = deserialize_message(rust_dump[("visualization_msgs/msg/MarkerArray", "example")],
                            MarkerArray)
    assert [k.id for k in m.markers] == [3, 4] and m.markers[0].type == Marker.SPHERE_LIST


def stripped(text):
    out = []
    for line in text.splitlines():
        code = line.split("#", 1)[0].rstrip()
        if code.strip():
            out.append(code)
    return out


def test_std_texts_match_the_installed_interfaces():
    import sys

    share = Path(sys.prefix) / "share"
    files = list((ROOT / "msgs" / "std").glob("*/*/*.*"))
    assert files
    for f in files:
        pkg, kind = f.parts[-3], f.parts[-2]
        installed = share / pkg / kind / f.name
        assert stripped(f.read_text()) == stripped(installed.read_text()), f
