# Bad input during a walk: absurd /cmd_vel values (clamped to the planner's speeds, 0.35 m/s,
# 0.15 m/s, 0.35 rad/s, with a log line) and three infeasible footstep plans (rejected: a log line
# and a REJECTED /footstep_status with the reason); the robot keeps walking, then stops.
# NaN / inf /cmd_vel values cannot be written in a scenario file (the loader accepts finite numbers
# only): tests/scenarios/test_walking_scenarios.py injects them into this scenario's run.
name: bad_commands
description: absurd /cmd_vel values clamped and infeasible footstep plans rejected, with log lines, while walking
robot: {variant: lower_body}
duration: 13.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {vx: 0.2}}
  - {t: 3.0, cmd_vel: {vx: 100.0}}            # absurd: clamped to 0.35 m/s
  - {t: 4.0, cmd_vel: {vx: 0.2}}
  - t: 4.5
    footsteps:                                 # out of reach: 1.5 m ahead
      frame_id: r_sole
      steps: [{side: left, position: [1.5, 0.362, 0.0]}]
  - t: 5.0
    footsteps:                                 # feet cross: the left sole on the right of the right one
      frame_id: r_sole
      steps: [{side: left, position: [0.2, -0.1, 0.0]}]
  - t: 5.5
    footsteps:                                 # too fast: a 0.1 s swing (minimum 0.3 s)
      frame_id: odom
      steps: [{side: left, position: [1.0, 0.181, 0.0], swing_duration: 0.1}]
  - {t: 6.0, cmd_vel: {wz: -50.0}}            # absurd: clamped to -0.35 rad/s (turn in place)
  - {t: 7.6, cmd_vel: {vy: 20.0}}             # absurd: clamped to 0.15 m/s (side steps)
  - {t: 9.2, cmd_vel: {vx: 0.0}}
nodes:
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0 (walk_forward.yaml)
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.14, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m] L: feet 0.28 m apart while walking (walk_forward.yaml)
  mpc_planner:
    walking:
      footsteps: *footsteps
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: log_count, node: footstep_planner, pattern: "cmd_vel\\.(vx|vy|wz) = .* clamped", min: 3}   # one per absurd value
  - {metric: log_count, node: footstep_planner, pattern: "footstep plan .* rejected: ", min: 3}
  - {metric: footstep_count, status: rejected, min: 3, max: 3}   # with their reasons
  - {metric: footstep_count, status: completed, min: 10, max: 10}   # it kept walking (10 steps)
  - {metric: final_speed, window: 0.5, max: 0.02}                # [m/s] then stopped standing
  - {metric: zmp_support_margin, min: 0.0}                       # [m]
  - {metric: foot_slip, max: 0.01}                               # [m]
  - {metric: foot_spin, max: 0.035}                              # [rad]
  - {metric: base_estimate_error, max: 0.02}  # [m] estimated vs true pelvis displacement (< the 2 cm touch-down tolerance)
