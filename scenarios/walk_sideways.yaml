# Walk sideways to the left on /cmd_vel: vy = 0.1 m/s from t = 2 s for 6.4 s (8 steps of 0.8 s; the
# leading foot steps 2L + 8 cm out, the trailing one closes to 2L - 8 cm, eq. 3.6), then stop:
# 0.64 m commanded, 8 steps + 1 closing step.
name: walk_sideways
description: lower body side-steps 0.64 m to the left on /cmd_vel 0.1 m/s and stops; travel within 10 %
robot: {variant: lower_body}
duration: 11.5                   # [s] sim time: the last touch-down at 9.55 s, then 1.5 s to settle (final_speed)
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {vy: 0.1}}   # [m/s]
  - {t: 8.4, cmd_vel: {vy: 0.0}}
nodes:
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0 (walk_forward.yaml)
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.181, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m] L = the stance width: side steps load the feet little, and the narrower L shortens them
  mpc_planner:
    walking:
      footsteps: *footsteps
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_displacement, axis: y, after: 2.0, min: 0.576, max: 0.704}   # [m] 0.64 m within 10 %
  - {metric: final_position_error, x: 0.0, y: 0.64, after: 2.0, max: 0.064}     # [m]
  - {metric: footstep_count, status: completed, min: 9, max: 9}
  - {metric: final_speed, window: 0.5, max: 0.02}                               # [m/s]
  - {metric: zmp_support_margin, min: 0.0}                                      # [m]
  - {metric: foot_slip, max: 0.01}                                              # [m]
  - {metric: foot_spin, max: 0.035}                                             # [rad]
  - {metric: base_estimate_error, max: 0.02}  # [m] estimated vs true pelvis displacement (< the 2 cm touch-down tolerance)
