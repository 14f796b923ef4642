# Walking on the thesis' narrow feet (§3.3.2): soles of 0.32 x 0.02 m, feet 2L = 0.35 m apart, a
# high weight on zero ankle-roll torque (qp.torque_weight_joints: with the default weights WALK-MAN
# does not stand on these soles, tests/unit/control/wbc/test_wbc_narrow_feet.py), a low lateral CoM
# weight (qp.w_com_y) and no force-distribution task (qp.w_force 0: eq. 5.18 would hold the
# double-support ZMP under the CoM, against the planned weight shift). The CoM is planned at the
# standing height and γ_y = γ_x (the thesis plans a lower CoM with γ_y >> γ_x). A 2 cm sole gives
# the ankle roll almost no moment, so the lateral CoM moves only as the LIPM makes it over the
# sole's line. Not passing yet (WALK-MAN falls after a few steps; README, docs/performance.md), so
# not in the CI suite.
name: walk_narrow_feet
description: lower body walks 1.6 m on the thesis' narrow feet (0.32 x 0.02 m soles); not passing yet (falls)
robot: {variant: lower_body, foot_size: [0.32, 0.02]}   # [m] sole length, width
duration: 13.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000, friction: 1.0}
commands:
  - {t: 2.0, cmd_vel: {vx: 0.2}}   # [m/s] x 8 s = 1.6 m
  - {t: 10.0, cmd_vel: {vx: 0.0}}
nodes:
  sim_bridge: {command_delay: 0}   # no actuation delay: the gait is studied without it first
  wbc:
    qp: {friction: 0.9, cop_margin: 0.002, torque_weight_joints: [LAnkLat, RAnkLat], torque_weights: [1.0, 1.0], w_com_y: 0.1, w_force: 0.0}   # [-], [m] CoP bound: 16 of 20 mm
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.175, foot_rectangle: [-0.16, 0.16, 0.0, 0.02]}   # [m] L (§3.3.2); the narrow soles (origin on the inner edge)
  mpc_planner:
    walking:
      footsteps: *footsteps
      mpc: {zmp_margin: 0.004}   # [m] of the 2 cm
      replanning: {strategy: event, threshold_x: 0.05, threshold_y: 0.05}   # [m]
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_displacement, axis: x, after: 2.0, min: 1.44, max: 1.76}   # [m] 1.6 m within 10 %
  - {metric: footstep_count, status: completed, min: 11, max: 11}             # 10 steps + 1 to stop
  - {metric: final_speed, window: 0.5, max: 0.02}                             # [m/s] stopped, standing
  - {metric: zmp_support_margin, min: 0.0}                                    # [m] measured ZMP in the support polygon
  - {metric: foot_slip, max: 0.01}                                            # [m] no loaded foot slides
  - {metric: foot_spin, max: 0.035}                                           # [rad] nor spins (2 deg)
  - {metric: cop_outside_sole, max: 0.001}                                    # [m] measured CoP of a loaded foot in its sole
