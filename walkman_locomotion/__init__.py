"""walkman's algorithms and their ROS 2 adapters (thesis: Yangwei You, 2018, WALK-MAN).

- `planning/`: footsteps (3.6), LIPM MPC (3.4, 3.7, 3.9), re-planning (3.10-3.11), forward
  models (ch. 4), regression foot placement (ch. 2).
- `control/`: the whole-body torque QP (5.5-5.19), position control (5.1-5.2).
- `estimation/`, `model/`: the floating base from the robot's sensors; the Pinocchio model.
- `scenario/`: scenario files and the criteria judged on a recording.
- `nodes/`: the thin rclpy adapters and their runtime; `orchestrator/`: `walkman run`.
- `recording/`: MCAP in and out; `tools/`: replay, rerun, plots and reports.
"""
