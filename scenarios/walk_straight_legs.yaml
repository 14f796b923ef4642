# Straight-leg walking (thesis §5.3.3): the LIPM planned above the reachable CoM height, with the
# thesis' gait: 1.5 s steps with (almost) no double support (swing 1.4 s, the shortest transfer
# 0.1 s), 0.15 m/s for 15 s (10 steps of 0.225 m), then stop standing. The legs stretched put the lower
# body's CoM at 0.948 m over the soles (0.924 m standing on bent knees); the MPC plans at 1.0 m
# (the thesis: 1.17 m for WALK-MAN's 1.15 m), so the CoM height task cannot be met and the stance
# knee stretches. The wbc keeps the knees off their stop at 0 (a straight leg is singular) with
# joint-limit rows (qp.joint_limit_*: every joint kept slow enough to stop 0.1 rad short of its
# limit at 10 rad/s^2) and a knee posture reference of 0.1 rad (standing: 0.6).
# NOT PASSING YET, one criterion: the stance knee is not straight enough (median 0.22 rad in
# single support; criterion 0.15). Measured on 2026-12-22: no fall, no slip (2.1 mm), no spin
# (0.013 rad), ZMP in the support polygon (+0.02 mm), knee never into its stop (min 0.053 rad),
# stance knee torque RMS 58 N m (0.61x) where the same gait on bent knees (this file without
# com_height and the posture_* lines) gives 95 N m and a median knee of 0.71 rad (the thesis:
# "about half").
# The stance knee is straight (~0.05 rad) mid-stance and bends to ~0.5 rad in the weight
# acceptance after each touch-down. Straighter did not stay up: planned at 1.03 m, or at 1.0 m
# with the CoM height weight 2.5x, the knee reached its stop and WALK-MAN fell at ~4.5 s; with
# walk_forward's 0.8 s steps the knee stretched too fast after each touch-down and the feet slid
# 2-3 cm. Also tried (2026-12-23), knee medians: planned at 0.97 m 0.33 rad; com_kd 20 0.23
# (ZMP 1 um outside); 0.98 m with com_kp 80 0.19 (ZMP 0.5 mm outside). A stronger leg posture
# task (qp.w_posture 1e-2 or 3e-2, or 1e-2 with posture_kp 100, kd 20) fell at 3.8-4.1 s
# (2026-12-23 evening). Not in the CI suite.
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
  sim_bridge: {command_delay: 0}   # the tries below ran without the walking graph's 1-tick delay (not passing either way)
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
  - {metric: stance_joint, joint: KneeSag, stat: median, after: 2.5, before: 17.0, max: 0.15}   # [rad] nearly straight (bent: 0.71)
  - {metric: stance_joint, joint: KneeSag, stat: min, after: 2.5, before: 17.0, min: 0.0}       # [rad] never hyperextended (into the stop)
  - {metric: stance_joint, joint: KneeSag, quantity: torque, stat: rms, after: 2.5, before: 17.0, max: 81.0}  # [N m] < 0.85 x the bent-knee gait's 95
  - {metric: zmp_support_margin, min: 0.0}                                    # [m] measured ZMP in the support polygon
  - {metric: foot_slip, max: 0.01}                                            # [m] no loaded foot slides
  - {metric: foot_spin, max: 0.035}                                           # [rad] nor spins (2 deg)
  - {metric: torque_limit_ratio, max: 1.0}
