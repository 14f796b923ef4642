"""Test node: prints a last words line and exits 1 after `delay` s (no rclpy)."""

import sys
import time

time.sleep(0.5)
print("boom: walkman_test_crasher gives up", flush=True)
sys.exit(1)
