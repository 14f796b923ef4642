# Push recovery while walking (thesis §3.3.3): walk_forward's 0.3 m/s walk, pushed on the pelvis
# 200 N x 0.1 s three times (from the left at 4 s, from behind at 6 s, from the right at 8 s), with
# event-triggered re-planning at the thesis' 2 cm CoM error and the footstep-optimizing MPC
# (eq. 3.7-3.8): the MPC moves the next footholds (a side step) and walking goes on; with the
# predefined-footstep MPC (eq. 3.4) the same pushes make WALK-MAN fall. The footstep weights δ = 30,
# β = 0.4 (the foothold pulled harder to its nominal, the CoM velocity error weighted more than the
# thesis-like δ = 10, β = 0.1) make the recovery independent of the planner's period
# (bench/bench_push_robustness.py). The friction ratio is not a criterion here: at an impact it
# briefly reaches the floor's mu, and foot_slip checks that the loaded feet do not slide.
name: walk_push
description: lower body walks 2.4 m forward at 0.3 m/s, pushed 200 N x 0.1 s on the pelvis three times; steps to recover (optimized footsteps)
robot: {variant: lower_body}
duration: 13.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {vx: 0.3}}   # [m/s]
  - {t: 10.0, cmd_vel: {vx: 0.0}}
disturbances:
  - {t: 4.0, duration: 0.1, body: base_link, force: [0.0, 200.0, 0.0]}    # [s], [s], [N] world
  - {t: 6.0, duration: 0.1, body: base_link, force: [200.0, 0.0, 0.0]}
  - {t: 8.0, duration: 0.1, body: base_link, force: [0.0, -200.0, 0.0]}
nodes:
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.14, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m]
  mpc_planner:
    walking:
      footsteps: *footsteps
      optimize_footsteps: true     # eq. 3.7-3.8: footholds are decision variables
      footstep_mpc: {footstep_weight: 30.0, velocity_weight: 0.4}   # δ [1/m^2], β [1/(m/s)^2]
      replanning: {strategy: event, threshold_x: 0.02, threshold_y: 0.02}   # [m] thesis §3.3.3
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_displacement, axis: x, after: 2.0, min: 2.16, max: 2.64}   # [m] 2.4 m within 10 %
  - {metric: final_position_error, x: 2.4, y: 0.0, after: 2.0, max: 0.24}     # [m] pushed, back on course
  - {metric: touchdown_position_error, min: 0.03}   # [m] footholds moved from the nominal steps to recover
  - {metric: final_speed, window: 0.5, max: 0.02}   # [m/s] stopped, standing
  - {metric: zmp_support_margin, min: 0.0}          # [m] measured ZMP in the support polygon
  - {metric: foot_slip, max: 0.01}                  # [m] no loaded foot slides
  - {metric: foot_spin, max: 0.035}                 # [rad] nor spins (2 deg)
  - {metric: base_estimate_error, max: 0.02}        # [m] estimated vs true pelvis displacement
  - {metric: torque_limit_ratio, max: 1.0}          # [-] measured joint torques within limits
  - {metric: cop_outside_sole, max: 0.001}          # [m] measured CoP of a loaded foot in its sole
