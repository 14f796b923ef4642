# Blind 5 cm step up and down (thesis §3.3.1): as blind_step_up, on a platform spanning
# x = 0.60..1.00 m, then down the same way (to x = 1.20: heel 4 cm past the far edge). Up, the wbc's
# `early_touchdown` takes the early-loaded swing sole as a contact. Down, the sole finds no ground
# when its touch-down is due: with `footsteps.late_touchdown_speed` (both planners) it goes on down
# at 0.4 m/s and the touch-down waits for its contact (at most 0.25 s), while the MPC plans on the
# stance sole; slower, it arrives too late to stop the CoM over the stance sole. At each touch-down
# the planners re-anchor on the landed sole (eq. 3.9 CoM height profile continued). The long single
# support on the platform relies on the simulator's elliptic friction cone (walkman_description's
# MJCF). One criterion is a known miss (cop_outside_sole, at the step-down impact: README,
# tests/scenarios/test_walking_scenarios.py KNOWN_MISSES).
name: blind_step
description: lower body steps blindly up and down a 5 cm platform (planners assume flat ground); no fall
robot: {variant: lower_body}
duration: 14.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
terrain:
  - {type: flat}
  - {type: box, size: [0.4, 1.5, 0.05], position: [0.8, 0.0, 0.025]}   # [m] top at z = 0.05, x = 0.60..1.00
commands:
  - t: 2.0
    footsteps:
      frame_id: odom
      steps:                     # [m], [rad], [m], [s], [s]; z = 0: the planner does not know the step
        - {side: right, position: [0.16, -0.181, 0.0], yaw: 0.0}
        - {side: left,  position: [0.32,  0.181, 0.0], yaw: 0.0}
        - {side: right, position: [0.32, -0.181, 0.0], yaw: 0.0}
        - {side: left,  position: [0.80,  0.181, 0.0], yaw: 0.0, swing_height: 0.14, swing_duration: 1.2, transfer_duration: 0.5}
        - {side: right, position: [0.80, -0.181, 0.0], yaw: 0.0, swing_height: 0.14, swing_duration: 1.2, transfer_duration: 0.5}
        - {side: left,  position: [1.20,  0.181, 0.0], yaw: 0.0, swing_height: 0.14, swing_duration: 1.2, transfer_duration: 0.5}
        - {side: right, position: [1.20, -0.181, 0.0], yaw: 0.0, swing_height: 0.14, swing_duration: 1.2, transfer_duration: 0.5}
nodes:
  sim_bridge: {}
  wbc:
    early_touchdown: true
    # [-] the floor's mu is 1.0; [N] the stance on the platform kept loaded; [m] a CoP margin
    # wider than the default for the walking graph's one-tick actuation delay
    qp: {friction: 0.9, min_normal_force: 100.0, cop_margin: 0.012}
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.181, foot_rectangle: [-0.16, 0.16, -0.07, 0.09], max_step_forward: 0.5, late_touchdown_speed: 0.4}  # [m], [m/s]
  mpc_planner:
    walking:
      footsteps: *footsteps
      swing_xy_fraction: 0.8
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: footstep_count, status: completed, min: 7, max: 7}
  - {metric: footstep_count, status: rejected, max: 0}
  - {metric: pelvis_displacement, axis: z, after: 1.0, max: 0.01, min: -0.01}   # [m] back on the floor
  - {metric: pelvis_displacement, axis: z, after: 8.6, min: -0.06, max: -0.04}  # [m] from on the platform: 5 cm down
  - {metric: pelvis_displacement, axis: x, after: 1.0, min: 1.10, max: 1.30}    # [m] the feet went 1.20
  - {metric: touchdown_position_error, max: 0.02}     # [m] horizontal, measured sole vs command
  - {metric: final_speed, window: 0.5, max: 0.02}     # [m/s] standing on the platform
  - {metric: zmp_support_margin, min: 0.0}            # [m] measured ZMP in the support polygon
  - {metric: cop_outside_sole, max: 0.001}            # [m] measured CoP of a loaded foot in its sole; 1 mm: contact-point numerics
  - {metric: foot_slip, max: 0.01}                    # [m]
  - {metric: foot_spin, max: 0.035}                   # [rad]
  - {metric: base_estimate_error, max: 0.02}          # [m] estimated vs true pelvis displacement
