# Walk six given footsteps (a walkman_msgs/FootstepPlan on /footsteps, frame odom): two straight
# steps, a slower higher step turning 0.15 rad, a 0.3 rad turn, a closing step and a side step of
# 8 cm. The footstep planner validates the plan and reports each touch-down (COMPLETED, commanded
# and measured sole) on /footstep_status; each must land within 2 cm and 5 deg of its command.
name: footstep_plan
description: lower body walks six given footsteps (straight, turning, side step); each lands within 2 cm and 5 deg
robot: {variant: lower_body}
duration: 10.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - t: 2.0
    footsteps:
      frame_id: odom
      steps:                     # [m], [rad], [m], [s], [s]
        - {side: right, position: [0.200, -0.181, 0.0], yaw: 0.00, swing_height: 0.06, swing_duration: 0.6, transfer_duration: 0.4}
        - {side: left,  position: [0.400,  0.181, 0.0], yaw: 0.00}
        - {side: right, position: [0.627, -0.159, 0.0], yaw: 0.15, swing_height: 0.08, swing_duration: 0.8}
        - {side: left,  position: [0.727,  0.243, 0.0], yaw: 0.30, transfer_duration: 0.3}
        - {side: right, position: [0.833, -0.103, 0.0], yaw: 0.30}
        - {side: left,  position: [0.701,  0.323, 0.0], yaw: 0.30}
nodes:
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9}            # [-] the floor's mu is 1.0 (walk_forward.yaml)
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.181, foot_rectangle: [-0.16, 0.16, -0.07, 0.09]}  # [m] L = the stance width (in place / given footholds)
  mpc_planner:
    walking:
      footsteps: *footsteps
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: footstep_count, status: completed, min: 6, max: 6}
  - {metric: footstep_count, status: rejected, max: 0}
  - {metric: touchdown_position_error, max: 0.02}     # [m] measured sole vs command, each step
  - {metric: touchdown_yaw_error, max: 0.0873}        # [rad] 5 deg
  - {metric: final_speed, window: 0.5, max: 0.02}     # [m/s]
  - {metric: zmp_support_margin, min: 0.0}            # [m]
  - {metric: foot_slip, max: 0.01}                    # [m]
  - {metric: foot_spin, max: 0.035}                   # [rad]
  - {metric: base_estimate_error, max: 0.02}  # [m] estimated vs true pelvis displacement (< the 2 cm touch-down tolerance)
