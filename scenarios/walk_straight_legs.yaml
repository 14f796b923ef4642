# Straight-leg walking (thesis §5.3.3) with the thesis' gait: 1.5 s steps with almost no double
# support (swing 1.4 s, transfer 0.1 s), 0.15 m/s for 15 s (10 steps of 0.225 m), then stop standing.
# The MPC plans the LIPM at 1.0 m, above the 0.948 m that the stretched legs put the lower body's CoM
# over the soles, so the CoM height task cannot be met and the stance knee stretches. The wbc keeps
# the knees off their stop at 0 (a straight leg is singular) with joint-limit rows
# (qp.joint_limit_*: every joint slow enough to stop 0.1 rad short of its limit at 10 rad/s^2) and a
# knee posture reference of 0.1 rad (standing: 0.6). Not passing yet, one criterion: the stance knee
# bends again in the weight acceptance after each touch-down, so its single-support median stays
# above the 0.15 rad bound (README, docs/performance.md); not in the CI suite.
name: walk_straight_legs
description: lower body walks 2.25 m on stretched stance legs (LIPM planned above reach, 1.5 s steps); not passing yet (knee median)
robot: {variant: lower_body}
duration: 21.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {vx: 0.15}}   # [m/s] x 1.5 s = 0.225 m steps
  - {t: 17.0, cmd_vel: {vx: 0.0}}
nodes:
  sim_bridge: {command_delay: 0}   # no actuation delay: the gait is studied without it first
  wbc:
    qp: {friction: 0.9, joint_limit_horizon: 0.02, joint_limit_margin: 0.1, joint_limit_braking: 10.0}   # [-], [s], [rad], [rad/s^2]
    posture_joints: [LKneeSag, RKneeSag]
    posture_angles: [0.1, 0.1]     # [rad] the standing posture's knees: 0.6
  footstep_planner:
    max_forward_speed: 0.19        # [m/s] x 1.5 s steps < the 0.3 m reach
    max_backward_speed: 0.09
    max_lateral_speed: 0.09
    max_yaw_rate: 0.19             # [rad/s]
    footsteps: &footsteps {half_foot_distance: 0.14, foot_rectangle: [-0.16, 0.16, -0.07, 0.09], swing_duration: 1.4, transfer_duration: 0.1}  # [m] L; the model's soles; [s] the thesis' 1.5 s steps
  mpc_planner:
    walking:
      footsteps: *footsteps
      mpc: {com_height: 1.0}       # [m] above the 0.948 m the stretched legs reach
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_displacement, axis: x, after: 2.0, min: 2.03, max: 2.48}   # [m] 2.25 m within 10 %
  - {metric: footstep_count, status: completed, min: 11, max: 11}             # 10 steps + 1 to stop
  - {metric: final_speed, window: 0.5, max: 0.02}                             # [m/s] stopped, standing
  - {metric: stance_joint, joint: KneeSag, stat: median, after: 2.5, before: 17.0, max: 0.15}   # [rad] nearly straight
  - {metric: stance_joint, joint: KneeSag, stat: min, after: 2.5, before: 17.0, min: 0.0}       # [rad] never hyperextended (into the stop)
  - {metric: stance_joint, joint: KneeSag, quantity: torque, stat: rms, after: 2.5, before: 17.0, max: 81.0}  # [N m] below the same gait on bent knees
  - {metric: zmp_support_margin, min: 0.0}                                    # [m] measured ZMP in the support polygon
  - {metric: foot_slip, max: 0.01}                                            # [m] no loaded foot slides
  - {metric: foot_spin, max: 0.035}                                           # [rad] nor spins (2 deg)
  - {metric: torque_limit_ratio, max: 1.0}
