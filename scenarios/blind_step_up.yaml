# Blind 5 cm step up (thesis §3.3.1): the planners assume flat ground (every footstep at z = 0)
# and track in the support-foot frame. A 5 cm platform starts at x = 0.60 m. WALK-MAN walks up
# to it (the feet side by side at x = 0.32: toes 12 cm before the edge), then steps up with a
# long, slow step (0.48 m ahead of the stance sole, 1.2 s swing, 14 cm apex: the 0.32 m sole
# lands with its heel 4 cm past the edge) and brings the other foot beside it.
# - The swing sole meets the platform before the schedule's touch-down: the wbc's
#   `early_touchdown` makes it a contact when its F/T sensor loads while descending (without
#   it the robot falls: the QP pushes the foot on towards z = 0 with no wrench allowed on it).
# - `swing_xy_fraction: 0.8`: each swing is over its foothold at 80 % and comes down
#   vertically, so the early touch-down lands where planned (with the whole swing horizontal
#   the sole lands 4 cm short, its heel on the edge).
# - At the touch-down the planner re-anchors on the landed sole (measured: 5 cm up), so the
#   second foot's swing lands on the platform too and the CoM height follows the support soles
#   (eq. 3.9 profile, continued from the one in force).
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
