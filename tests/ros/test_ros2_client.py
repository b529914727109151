"""wrt_msgs types over DDS between a Rust ros2-client node (msgs/examples/ros2_peer.rs) and rclpy.

Rust publishes the example ContactObservation; once rclpy has it, rclpy publishes the example
Belief until Rust has it and prints it back, re-encoded. Both values must arrive exactly.
"""

import os
import subprocess
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from test_cdr import examples
from wrt_msgs.msg import Belief, ContactObservation


def peer_cmd():
    exe = os.environ.get("WRT_ROS2_PEER")
    if exe:
        return [exe]
    return ["cargo", "run", "-q", "-p", "wrt_msgs", "--example", "ros2_peer"]


def test_rust_and_rclpy_exchange_wrt_msgs(rust_dump, dds_domain):
    ex_values = examples()
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=dds_domain)
    env = dict(os.environ, ROS_DOMAIN_ID=str(dds_domain))
    peer = subprocess.Popen(
        peer_cmd(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )
    try:
        node = rclpy.create_node("python_peer", namespace="/wrt_test", context=ctx)
        got = []
        node.create_subscription(ContactObservation, "/wrt/from_rust", got.append, 10)
        pub = node.create_publisher(Belief, "/wrt/from_python", 10)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        deadline = time.monotonic() + 30
        while peer.poll() is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
            if got:
                pub.publish(ex_values["wrt_msgs/msg/Belief"])
        out, err = peer.communicate(timeout=10)
        assert peer.returncode == 0, err
        assert got, "no ContactObservation from Rust"
        assert got[0] == ex_values["wrt_msgs/msg/ContactObservation"]
        type_name, hexed = out.strip().split("\t")
        assert type_name == "wrt_msgs/msg/Belief"
        assert bytes.fromhex(hexed) == rust_dump[("wrt_msgs/msg/Belief", "example")]
        ex.shutdown()
        node.destroy_node()
    finally:
        if peer.poll() is None:
            peer.kill()
            peer.wait()
        rclpy.shutdown(context=ctx)
