# Walk an arc on /cmd_vel: vx = 0.2 m/s with wz = 0.2 rad/s together from t = 2 s for 8 s (10 steps,
# 0.16 m and 0.16 rad each, eq. 3.6), then stop. Commanded twist integrated (unicycle, radius 1 m):
# yaw 1.6 rad, end point (sin 1.6, 1 - cos 1.6) = (1.000, 1.029) m, path 1.6 m. The footsteps of
# eq. 3.6 land their midpoint at (0.915, 1.107) m (each stride turned by the new heading).
name: walk_arc
description: lower body walks a 1 m radius arc on /cmd_vel (0.2 m/s, 0.2 rad/s) for 1.6 rad and stops
robot: {variant: lower_body}
duration: 13.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {vx: 0.2, wz: 0.2}}   # [m/s], [rad/s]
  - {t: 10.0, cmd_vel: {vx: 0.0, wz: 0.0}}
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
  - {metric: yaw_change, after: 2.0, min: 1.4255, max: 1.7745}                      # [rad] 1.6 +- 10 deg
  - {metric: final_position_error, x: 1.000, y: 1.029, after: 2.0, max: 0.16}       # [m] 10 % of the 1.6 m path
  - {metric: footstep_count, status: completed, min: 11, max: 11}
  - {metric: final_speed, window: 0.5, max: 0.02}                                   # [m/s]
  - {metric: zmp_support_margin, min: 0.0}                                          # [m]
  - {metric: foot_slip, max: 0.01}                                                  # [m]
  - {metric: foot_spin, max: 0.035}                                                 # [rad]
  - {metric: base_estimate_error, max: 0.02}  # [m] estimated vs true pelvis displacement (< the 2 cm touch-down tolerance)
  - {metric: base_yaw_estimate_error, max: 0.087}  # [rad] estimated vs true heading change (< the 5 deg touch-down tolerance)
