# Blind 5 cm step up (thesis §3.3.1): the planners assume flat ground (every footstep at z = 0) and
# track in the support-foot frame. WALK-MAN walks up to a platform whose edge is at x = 0.60 m (feet
# side by side at x = 0.32), steps up with a long, slow step (0.48 m, 1.2 s swing, 14 cm apex: the
# heel lands 4 cm past the edge) and brings the other foot beside it. The swing sole meets the
# platform before its touch-down is due: the wbc's `early_touchdown` makes it a contact when its F/T
# sensor loads while descending (otherwise the QP pushes the foot on towards z = 0 with no wrench
# allowed on it). `swing_xy_fraction: 0.8` brings each swing over its foothold at 80 % of the swing,
# then straight down, so an early touch-down lands where planned. At the touch-down the planners
# re-anchor on the landed sole, so the second foot lands on the platform too and the CoM height
# follows the support soles (eq. 3.9 profile).
name: blind_step_up
description: lower body steps blindly up a 5 cm platform (planner assumes flat ground); no fall, pelvis 5 cm higher
robot: {variant: lower_body}
duration: 10.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
terrain:
  - {type: flat}
  - {type: box, size: [1.0, 1.5, 0.05], position: [1.1, 0.0, 0.025]}   # [m] top at z = 0.05, edge at x = 0.60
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
nodes:
  sim_bridge: {}
  wbc:
    early_touchdown: true
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0 (walk_forward.yaml)
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.181, foot_rectangle: [-0.16, 0.16, -0.07, 0.09], max_step_forward: 0.5}  # [m]
  mpc_planner:
    walking:
      footsteps: *footsteps
      swing_xy_fraction: 0.8
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: footstep_count, status: completed, min: 5, max: 5}
  - {metric: footstep_count, status: rejected, max: 0}
  - {metric: pelvis_displacement, axis: z, after: 1.0, min: 0.04, max: 0.06}   # [m] up the 5 cm step
  - {metric: pelvis_displacement, axis: x, after: 1.0, min: 0.70, max: 0.90}   # [m] the feet went 0.80
  - {metric: touchdown_position_error, max: 0.02}     # [m] horizontal, measured sole vs command
  - {metric: final_speed, window: 0.5, max: 0.02}     # [m/s] standing on the platform
  - {metric: zmp_support_margin, min: 0.0}            # [m] measured ZMP in the support polygon
  - {metric: cop_outside_sole, max: 0.001}            # [m] measured CoP of a loaded foot in its sole; 1 mm: contact-point numerics
  - {metric: foot_slip, max: 0.01}                    # [m]
  - {metric: foot_spin, max: 0.035}                   # [rad]
  - {metric: base_estimate_error, max: 0.02}          # [m] estimated vs true pelvis displacement
