"""A wrt_msgs message over real Fast DDS between two rclpy nodes, inside the isolated namespace."""

import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from wrt_msgs.msg import ContactObservation


def test_contact_observation_travels(dds_domain):
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=dds_domain)
    try:
        pub_node = rclpy.create_node("wrt_test_pub", context=ctx)
        sub_node = rclpy.create_node("wrt_test_sub", context=ctx)
        got = []
        sub_node.create_subscription(ContactObservation, "/wrt/contact", got.append, 10)
        pub = pub_node.create_publisher(ContactObservation, "/wrt/contact", 10)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(pub_node)
        ex.add_node(sub_node)
        msg = ContactObservation(command_id=7, outcome=ContactObservation.OUTCOME_FAILED,
                                 touched=[False, True], forces=[0.0, 1.5])
        deadline = time.monotonic() + 10
        while not got and time.monotonic() < deadline:
            pub.publish(msg)
            ex.spin_once(timeout_sec=0.1)
        assert got, "no message within 10 s"
        assert got[0] == msg
        ex.shutdown()
        pub_node.destroy_node()
        sub_node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
