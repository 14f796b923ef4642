# blind_step with foot placement by the chapter-4 forward models (thesis §4.3.3: the planar biped
# crosses a 5 cm stair blindly): the same blind 5 cm step up and down (platform x = 0.60..1.00 m,
# planners assume flat ground), the same footstep plan on /footsteps, nodes and criteria as
# blind_step, with the forward_model_replanner moving the touchdowns the step up and down disturb
# and the predefined-footstep MPC (eq. 3.4) planning over them.
# NOT PASSING with forward_model; what each foot placement measured: docs/forward_models.md.
name: fm_blind_step
description: lower body steps blindly up and down a 5 cm platform with forward-model foot placement; NOT PASSING
robot: {variant: lower_body}
duration: 14.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
foot_placement: forward_model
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
