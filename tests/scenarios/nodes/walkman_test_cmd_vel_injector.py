"""Test node: publishes given /cmd_vel values (NaN / inf allowed) once each at given sim times.

Parameters: `times` [s] (double array) and `values`, a JSON list of [vx, vy, wz] per time (Python's
json reads NaN and Infinity). What a scenario file cannot express: its loader takes finite numbers.
"""

import json
import sys

import rclpy
from geometry_msgs.msg import Twist, Vector3
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from walkman_msgs_py import topics
from walkman_msgs_py.qos import make_publisher, make_subscription
from walkman_msgs_py.time import stamp_to_seconds


def main() -> int:
    rclpy.init(args=sys.argv)
    node = Node("cmd_vel_injector")
    times = list(node.declare_parameter("times", [0.0]).value)
    values = json.loads(node.declare_parameter("values", "[[0, 0, 0]]").value)
    pending = sorted(zip(times, values, strict=True))
    publisher = make_publisher(node, topics.CMD_VEL)

    def on_clock(msg: Clock) -> None:
        t = stamp_to_seconds(msg.clock)
        while pending and pending[0][0] <= t:
            _, (vx, vy, wz) = pending.pop(0)
            publisher.publish(
                Twist(linear=Vector3(x=float(vx), y=float(vy)), angular=Vector3(z=float(wz)))
            )
            node.get_logger().info(f"t={t:.3f} s: injected cmd_vel ({vx}, {vy}, {wz})")

    make_subscription(node, topics.CLOCK, on_clock)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
