# Blind 5 cm step up and down (thesis §3.3.1: "blind 5 cm stair up and down"): the planners
# assume flat ground (every footstep at z = 0) and track in the support-foot frame. A 5 cm
# platform spans x = 0.60..1.00 m. WALK-MAN walks up to it (the feet side by side at x = 0.32:
# toes 12 cm before the edge), steps up with a long, slow step (0.48 m ahead of the stance sole,
# 1.2 s swing, 14 cm apex: the 0.32 m sole lands with its heel 4 cm past the edge), brings the
# other foot beside it, then steps down the same way (to x = 1.20: heel 4 cm past the far edge).
# - Up, the swing sole meets the platform before its touch-down is due: the wbc's
#   `early_touchdown` makes it a contact when its F/T sensor loads while descending (without it
#   the robot falls: the QP pushes the foot on towards z = 0 with no wrench allowed on it).
# - Down, the sole finds no ground when its touch-down is due: with
#   `footsteps.late_touchdown_speed` (both planners) it goes on down at 0.4 m/s and the
#   touch-down waits for its contact (at most 0.25 s, 10 cm); the MPC meanwhile plans on the
#   stance sole. Slower (0.2-0.35 m/s) it arrives too late: the CoM, swaying towards the new
#   foot, cannot be stopped over the stance sole and the robot falls sideways.
# - `swing_xy_fraction: 0.8`: each swing is over its foothold at 80 % and comes down vertically,
#   so an early or late touch-down lands where planned (with the whole swing horizontal the
#   sole lands 4 cm short going up, its heel on the edge).
# - At each touch-down the planners re-anchor on the landed sole (measured: 5 cm up, then down),
#   so the second foot's swing lands on the same level and the CoM height follows the support
#   soles (eq. 3.9 profile, continued from the one in force).
# - The wbc logs the second up-step as landing 0.25 s early (in blind_step_up: 0.03 s): it lands
#   3 ms after its due time (8.150 s), so the MPC's generator waits for it and stretches the
#   swing once by the longest wait (0.25 s), the contact comes 3 ms later and lands it; the wbc's
#   "early" is against that stretched schedule (the same for the down-steps).
# - The long single support on the platform holds because the simulator's friction is Coulomb's
#   cone with stiff friction (MJCF `cone="elliptic" impratio="10"`, walkman_description): with
#   MuJoCo's default soft pyramid the stance sole crept 1.0-1.2 cm at 6 % of f_z.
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
    # [-] the floor's mu is 1.0; [N] the stance on the platform kept loaded; [m] with the walking
    # graph's 1 ms actuation delay the measured CoP left the sole by 1.03 mm with the 1 cm margin.
    # It still fails cop_outside_sole, by 19 um: in the step-down's 2.5 kN touch-down (t = 10.0
    # s) the QP puts the new foot's CoP at its front-inner bound and the sole rocks onto its toe
    # for ~3 ms (1.02 mm out). Margins of 1.2 and 1.4 cm give the same; contact_damping 0 to 30
    # moves it between 0.85 and 1.40 mm with no trend. The QP solved loosely (its full form at
    # eps_abs 1e-6, before the null-space form) gave 0.89 mm; solved to convergence, 1.02.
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
