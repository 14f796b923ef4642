# Push from behind while walking, foot placement by the chapter-4 forward models (thesis §4.3.3):
# walk_forward's 0.3 m/s walk on /cmd_vel, pushed on the pelvis from behind 2 s into the walk by
# the thesis' 100 N x 0.1 s, then at 7 s by the push giving WALK-MAN the velocity change per
# kilogram that 100 N x 0.1 s gives the thesis' planar biped: 10 N s / 31.0 kg (torso 19.8, two
# thighs 2.8, two shins 2.5, two soles 0.3: Tables 2.3, 4.1) = 0.323 m/s, times WALK-MAN's lower
# body 85.58 kg (walkman_description) = 27.6 N s = 276 N x 0.1 s. The predefined-footstep MPC
# (eq. 3.4) with the thesis' 2 cm event-triggered re-planning plans the CoM over the footholds the
# forward_model_replanner moves. The footstep MPC weights are walk_push's, used by
# `walkman run --foot-placement mpc` (eq. 3.7-3.8). The criteria: no fall, back on the 2.4 m course
# and stopped standing, the measured ZMP in the support polygon, no slip.
# NOT PASSING with forward_model; what each foot placement measured: docs/forward_models.md.
name: fm_push_sagittal
description: lower body walks at 0.3 m/s, pushed from behind 100 N x 0.1 s and 276 N x 0.1 s (the planar biped's dv per kg); forward-model foot placement; NOT PASSING
robot: {variant: lower_body}
duration: 13.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
foot_placement: forward_model
commands:
  - {t: 2.0, cmd_vel: {vx: 0.3}}   # [m/s]
  - {t: 10.0, cmd_vel: {vx: 0.0}}
disturbances:
  - {t: 4.0, duration: 0.1, body: base_link, force: [100.0, 0.0, 0.0]}    # [s], [s], [N] world: 10 N s
  - {t: 7.0, duration: 0.1, body: base_link, force: [276.0, 0.0, 0.0]}    # 27.6 N s
nodes:
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.14, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m]
  mpc_planner:
    walking:
      footsteps: *footsteps
      footstep_mpc: {footstep_weight: 30.0, velocity_weight: 0.4}   # δ [1/m^2], β [1/(m/s)^2]
      replanning: {strategy: event, threshold_x: 0.02, threshold_y: 0.02}   # [m] thesis §3.3.3
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_displacement, axis: x, after: 2.0, min: 2.16, max: 2.64}   # [m] 2.4 m within 10 %
  - {metric: final_position_error, x: 2.4, y: 0.0, after: 2.0, max: 0.24}     # [m] pushed, back on course
  - {metric: final_speed, window: 0.5, max: 0.02}   # [m/s] stopped, standing
  - {metric: zmp_support_margin, min: 0.0}          # [m] measured ZMP in the support polygon
  - {metric: foot_slip, max: 0.01}                  # [m] no loaded foot slides
  - {metric: foot_spin, max: 0.035}                 # [rad] nor spins (2 deg)
  - {metric: cop_outside_sole, max: 0.001}          # [m] measured CoP of a loaded foot in its sole
