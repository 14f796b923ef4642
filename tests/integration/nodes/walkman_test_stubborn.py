"""Test node: ignores SIGINT and SIGTERM (like a hung rclpy spin); only SIGKILL ends it."""

import signal
import time

signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)
print("STUBBORN READY", flush=True)
while True:
    time.sleep(0.1)
