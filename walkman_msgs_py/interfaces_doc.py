"""Write docs/interfaces.md from the topic table and the .msg files.

Run `python -m walkman_msgs_py.interfaces_doc` (no arguments) after changing either.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
from collections.abc import Sequence

from walkman_msgs_py.topics import markdown_table

ROOT = pathlib.Path(__file__).resolve().parents[1]
MSG_DIR = ROOT / "walkman_msgs_py" / "walkman_msgs" / "msg"

HEADER = """# Interfaces: the walkman graph's contract

Everything a node, a driver or a user tool needs to talk to the graph. The table is generated from
`walkman_msgs_py/topics.py` (the single source: `python -m walkman_msgs_py.interfaces_doc` rewrites
this page, `tests/contract/test_interfaces_doc.py` keeps them equal). Common_interfaces types are
used wherever one fits, so stock ROS 2 tools can talk to the graph; the rest are in the interface
package `walkman_msgs` (sources in `walkman_msgs_py/walkman_msgs/`, built by the install; a stock
ROS 2 user builds the same package with `colcon build`).

## Conventions
- Units SI (m, s, rad, N, N m); axes REP-103 (x forward, y left, z up).
- Frames (REP-105/120): `world` (simulator only), `odom` (estimator frame, drifts; planner
  references live here), `base_link` (pelvis), `l_sole`, `r_sole`, `l_foot_ft`, `r_foot_ft`,
  `imu_link`.
- Quaternions xyzw (ROS order) in every message and record; MuJoCo's wxyz converts only in
  `walkman_msgs_py/frames.py`.
- Stamps: every message of one control tick carries the tick's sim time; a `JointCommand` carries
  the stamp of the state it answers (lockstep drivers wait for it). Nodes other than the simulator
  run with `use_sim_time: true`.
- Foot F/T: the wrench the ground exerts on the foot, in the sensor frame, at its origin (standing:
  force z > 0).
- IMU: orientation of `imu_link` in a gravity-aligned frame, angular velocity and specific force in
  `imu_link` (+9.81 m/s² on z at rest, upright).
- Joint law of every driver (thesis App. A): τ = τ_ref + Kp (q_ref − q) + Kd (q̇_ref − q̇), clipped
  to the joint torque limit.

## QoS profiles
- stream: the 1 kHz state (the driver's sensors, the wbc's estimate). Written reliable, keep last
  10, volatile (a reliable reader, the recorder, gets every sample); the loop reads them best
  effort (as `SensorDataQoS`: it matches a reliable or a best-effort driver, and a reliable writer
  keeps no acknowledgement state for it, which saves the writer CPU: `bench/bench_dds.py`). In
  lockstep a lost sample costs time, not the run: the bridge publishes a state again when its
  answer does not come (`startup_republish`); the wbc takes the reference of a later estimate.
- sensor / command: reliable, keep last 10, volatile (diagnostics, plots; reference, commands).
- latched: reliable, keep last 1, transient local (`/robot_description`, the active footstep plan).
- events: reliable, keep last 100, volatile (footstep plans, corrections and status).
- clock: written reliable, keep last 1; read best effort (as rclpy's own `/clock` subscriber).

## Topics

"""


def render() -> str:
    """The whole page."""
    msgs = "".join(
        f"\n### `walkman_msgs/msg/{p.stem}`\n\n```\n{p.read_text().rstrip()}\n```\n"
        for p in sorted(MSG_DIR.glob("*.msg"))
    )
    return HEADER + markdown_table() + "\n## Messages of `walkman_msgs`\n" + msgs


def main(argv: Sequence[str] | None = None) -> int:
    """Rewrite docs/interfaces.md (no options; `--help` prints the module docstring)."""
    parser = argparse.ArgumentParser(
        prog="python -m walkman_msgs_py.interfaces_doc",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.parse_args(argv)
    (ROOT / "docs" / "interfaces.md").write_text(render())
    print("wrote docs/interfaces.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
