# Turn 90 deg in place (thesis Fig. 3-3): /cmd_vel wz = (pi/12) / 0.8 s from t = 2 s for 4.8 s, so
# six steps of 15 deg (eq. 3.6 with M = 0: the feet turn about their midpoint), then a closing step.
# Re-planning deadband 5 cm (see walk_forward.yaml).
name: turn_in_place
description: lower body turns 90 deg in place on /cmd_vel in 6 steps of 15 deg; final yaw within 10 deg
robot: {variant: lower_body}
duration: 10.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {wz: 0.32725}}   # [rad/s] = 0.2618 rad per 0.8 s step
  - {t: 6.8, cmd_vel: {wz: 0.0}}       # 0.32725 rad/s x 4.8 s = pi/2
nodes:
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0 (walk_forward.yaml)
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.181, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m] L = the stance width (in place / given footholds)
  mpc_planner:
    walking:
      footsteps: *footsteps
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: yaw_change, after: 2.0, min: 1.3963, max: 1.7453}              # [rad] 90 deg +- 10 deg
  - {metric: final_position_error, x: 0.0, y: 0.0, after: 2.0, max: 0.05}   # [m] in place
  - {metric: footstep_count, status: completed, min: 7, max: 7}             # 6 turning + 1 closing
  - {metric: final_speed, window: 0.5, max: 0.02}                           # [m/s]
  - {metric: zmp_support_margin, min: 0.0}                                  # [m]
  - {metric: foot_slip, max: 0.01}                                          # [m]
  - {metric: foot_spin, max: 0.035}                                         # [rad]
  - {metric: base_estimate_error, max: 0.02}  # [m] estimated vs true pelvis displacement (< the 2 cm touch-down tolerance)
  - {metric: base_yaw_estimate_error, max: 0.087}  # [rad] estimated vs true heading change (< the 5 deg touch-down tolerance)
