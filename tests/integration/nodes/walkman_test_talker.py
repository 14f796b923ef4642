"""Test node: publishes `count` /clock ticks (+1 ms each) and /chatter strings, then exits 0."""

import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String


def main() -> int:
    rclpy.init(args=sys.argv)
    node = Node("talker")
    count = node.declare_parameter("count", 100).value
    rate = node.declare_parameter("rate", 500.0).value
    clock = node.create_publisher(Clock, "/clock", QoSProfile(depth=10))
    chatter = node.create_publisher(String, "/chatter", QoSProfile(depth=10))
    # Start once the recorder has discovered this participant: it then subscribes to /chatter (a
    # topic outside the table, found by its discovery poll). Discovery can take seconds here.
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and not any(
        i.node_name == "recorder" for i in node.get_subscriptions_info_by_topic("/chatter")
    ):
        time.sleep(0.01)
    time.sleep(0.2)
    print("TALKER START", flush=True)
    msg = Clock()
    for k in range(1, count + 1):
        msg.clock.sec, msg.clock.nanosec = divmod(k * 1_000_000, 1_000_000_000)
        clock.publish(msg)
        chatter.publish(String(data=f"hello {k}"))
        time.sleep(1.0 / rate)
    print(f"PROGRESS sim_time={count * 1e-3:.3f} rtf=1.0", flush=True)
    clock.wait_for_all_acked()
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
