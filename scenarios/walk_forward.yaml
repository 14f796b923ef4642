# Walk forward on /cmd_vel (thesis §3.2): 0.3 m/s from t = 2 s to t = 10 s (10 steps of 0.8 s),
# then stop standing. Footsteps from the velocity command (eq. 3.6, footstep_planner), LIPM MPC
# (eq. 3.4-3.5) with event-triggered re-planning (mpc_planner), whole-body QP (wbc). Commanded
# travel 0.3 m/s x 8 s = 2.4 m = 10 steps x 0.24 m; the zero command adds one closing step: 11
# touch-downs. Re-planning deadband 5 cm (the thesis' 2 cm is for push recovery, §3.3.3). Feet
# 2L = 0.28 m apart while walking (L = 0.14; the robot stands at 0.362): at the stance width the
# CoM sways wider and the stance foot's friction and yaw moment make it spin and slide. The wbc's
# friction model is the floor's (mu = 1.0, physics.friction) with a margin: 0.9.
name: walk_forward
description: lower body walks 2.4 m forward on /cmd_vel 0.3 m/s and stops standing; travel within 10 %
robot: {variant: lower_body}
duration: 13.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {vx: 0.3}}   # [m/s]
  - {t: 10.0, cmd_vel: {vx: 0.0}}
nodes:
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.14, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m] L; the model's soles
  mpc_planner:
    walking:
      footsteps: *footsteps
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_displacement, axis: x, after: 2.0, min: 2.16, max: 2.64}   # [m] 2.4 m within 10 %
  - {metric: final_position_error, x: 2.4, y: 0.0, after: 2.0, max: 0.24}     # [m] 10 % of 2.4 m
  - {metric: footstep_count, status: completed, min: 11, max: 11}             # 10 steps + 1 to stop
  - {metric: final_speed, window: 0.5, max: 0.02}                             # [m/s] stopped, standing
  - {metric: zmp_support_margin, min: 0.0}                                    # [m] measured ZMP in the support polygon
  - {metric: foot_slip, max: 0.01}                                            # [m] no loaded foot slides
  - {metric: foot_spin, max: 0.035}                                           # [rad] nor spins (2 deg)
  - {metric: base_estimate_error, max: 0.02}  # [m] estimated vs true pelvis displacement (< the 2 cm touch-down tolerance)
