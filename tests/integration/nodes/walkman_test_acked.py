"""Test node: `listen` subscribes /acked_test (reliable) until killed; `publish` sends bursts of
100 messages and prints how long each waited for the listener's acknowledgements."""

from __future__ import annotations

import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def main() -> int:
    rclpy.init()
    node = rclpy.create_node(f"acked_{sys.argv[1]}")
    if sys.argv[1] == "listen":
        node.create_subscription(String, "/acked_test", lambda m: None, QOS)
        print("LISTENING", flush=True)
        rclpy.spin(node)
        return 0
    pub = node.create_publisher(String, "/acked_test", QOS)
    while pub.get_subscription_count() < 1:
        time.sleep(0.01)
    time.sleep(0.3)
    for _ in range(int(sys.argv[2])):
        for i in range(100):
            pub.publish(String(data=str(i)))
        t0 = time.monotonic()
        acked = pub.wait_for_all_acked(Duration(seconds=10.0))
        print(f"ACKED {acked} {time.monotonic() - t0:.3f}", flush=True)
        time.sleep(0.37)  # a different phase of the heartbeat each time
    return 0


if __name__ == "__main__":
    sys.exit(main())
