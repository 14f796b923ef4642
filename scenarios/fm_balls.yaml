# Three thrown balls while walking, foot placement by the chapter-4 forward models (thesis §4.3.3:
# the COMAN-like robot survives three 1 kg balls at 10 m/s): walk_forward's 0.3 m/s walk on
# /cmd_vel; 1 kg balls (radius 0.1 m) at 10 m/s at the torso (the 20 kg load box on the pelvis,
# 1.55-1.70 m high), from the left 0.8 s into the walk, from the front 3.3 s in, from the right
# 6.0 s in (different phases of the 0.8 s step). Each is a MuJoCo free body that collides with the
# robot (walkman_sim_bridge/balls.py), released 0.7-1.0 m away where the walking pelvis will be
# (from walk_forward's ground truth); the controllers feel it only through the impact. 10 kg m/s
# each, half walk_push's 20 N s, but high on the torso. The footstep MPC weights are walk_push's,
# for `walkman run --foot-placement mpc`. The criteria: no fall, back on the 2.4 m course and
# stopped standing, ZMP in the support polygon, no slip.
# NOT PASSING with forward_model; what each foot placement measured: docs/forward_models.md.
name: fm_balls
description: lower body walks at 0.3 m/s, hit at the torso by three 1 kg balls at 10 m/s (left, front, right); forward-model foot placement; NOT PASSING
robot: {variant: lower_body}
duration: 13.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
foot_placement: forward_model
commands:
  - {t: 2.0, cmd_vel: {vx: 0.3}}   # [m/s]
  - {t: 10.0, cmd_vel: {vx: 0.0}}
disturbances:                    # [s], [kg], [m], [m] world, [m/s] world
  - {kind: ball, t: 3.0, mass: 1.0, radius: 0.1, position: [0.0, 1.0, 1.64], velocity: [0.0, -10.0, 0.0]}
  - {kind: ball, t: 5.4, mass: 1.0, radius: 0.1, position: [1.9, 0.0, 1.66], velocity: [-10.0, 0.0, 0.0]}
  - {kind: ball, t: 8.2, mass: 1.0, radius: 0.1, position: [1.56, -1.0, 1.64], velocity: [0.0, 10.0, 0.0]}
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
