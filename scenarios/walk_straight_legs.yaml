# Straight-leg walking (thesis §5.3.3): walk_forward's walk (0.3 m/s from t = 2 s to t = 10 s,
# then stop standing) with the LIPM planned above the reachable CoM height. The legs stretched
# put the lower body's CoM at 0.948 m over the soles (0.924 m standing on bent knees); the MPC
# plans at 0.97 m (the thesis: 1.17 m planned for WALK-MAN's 1.15 m), so the CoM height task
# cannot be met and the stance knee stretches. The wbc keeps the knees off their stop at 0 (a
# straight leg is singular) with joint-limit rows (qp.joint_limit_*: every joint kept slow
# enough to stop 0.1 rad short of its limit at 20 rad/s^2; without them the QP drove the knee
# into the stop and the robot fell) and a knee posture reference of 0.1 rad (standing: 0.6).
# NOT PASSING YET: the stance knee is nearly straight (median ~0.1 rad in single support,
# walk_forward 0.68) and its torque lower (RMS ~76 N m, walk_forward 103; the thesis: about
# half, with 1.5 s steps), but right after each touch-down the stance knee stretches at up to
# 2.7 rad/s, too fast to stop before the margin: it reaches the stop, the normal force dips
# (to ~60 N) and the foot slides 2-3 cm and spins up to 0.1 rad. Not in the CI suite.
name: walk_straight_legs
description: lower body walks 2.4 m on nearly straight stance legs (LIPM planned above reach); not passing yet (foot slip)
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
    qp: {friction: 0.9, joint_limit_horizon: 0.02, joint_limit_margin: 0.1, joint_limit_braking: 20.0}   # [-], [s], [rad], [rad/s^2]
    posture_joints: [LKneeSag, RKneeSag]
    posture_angles: [0.1, 0.1]     # [rad] the standing posture's knees: 0.6
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.14, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m] L; the model's soles
  mpc_planner:
    walking:
      footsteps: *footsteps
      mpc: {com_height: 0.97}      # [m] above the 0.948 m the stretched legs reach
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_displacement, axis: x, after: 2.0, min: 2.16, max: 2.64}   # [m] 2.4 m within 10 %
  - {metric: footstep_count, status: completed, min: 11, max: 11}             # 10 steps + 1 to stop
  - {metric: final_speed, window: 0.5, max: 0.02}                             # [m/s] stopped, standing
  - {metric: stance_joint, joint: KneeSag, stat: median, after: 2.5, before: 10.0, max: 0.15}   # [rad] nearly straight (walk_forward: 0.68)
  - {metric: stance_joint, joint: KneeSag, stat: min, after: 2.5, before: 10.0, min: 0.0}       # [rad] never hyperextended (into the stop)
  - {metric: stance_joint, joint: KneeSag, quantity: torque, stat: rms, after: 2.5, before: 10.0, max: 88.0}  # [N m] < 0.85 x walk_forward's 103
  - {metric: zmp_support_margin, min: 0.0}                                    # [m] measured ZMP in the support polygon
  - {metric: foot_slip, max: 0.01}                                            # [m] no loaded foot slides
  - {metric: foot_spin, max: 0.035}                                           # [rad] nor spins (2 deg)
  - {metric: torque_limit_ratio, max: 1.0}
