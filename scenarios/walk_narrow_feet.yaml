# Walking on the thesis' narrow feet (§3.3.2): soles of 0.32 x 0.02 m, feet 2L = 0.35 m apart,
# γ_y >> γ_x in the MPC (the lateral ZMP held on the sole's centre line), a high weight on zero
# ankle-roll torque in the wbc (qp.torque_weight_joints; with the default weights WALK-MAN does
# not even stand on these soles: tests/unit/test_wbc_narrow_feet.py). The thesis also plans a
# lower CoM (~0.76 m) and a low lateral CoM weight; here the CoM is planned at the standing 0.92 m.
# NOT PASSING YET: WALK-MAN falls. Measured on 2026-12-23 with this file: four steps, then a fall
# forward at 5.3 s. A 2 cm sole gives the ankle roll almost no moment, so in single support the
# lateral CoM can only move as the LIPM makes it over the sole's line. Two failures show in the
# recording:
# - in single support the QP's f_z swings 360-1010 N (m g = 840 N) and the CoM rises 2.5-3.5 cm
#   above its reference (likely because the CoP bound |m_x| <= (w/2) f_z ties roll moment to f_z);
# - the first weight shift from standing lags the plan (+0.03 m at lift-off where the plan had
#   +0.08), so the CoM leaves the left sole towards the right foot too fast and passes it.
# Tried (each falls, fall time in s): the thesis' low lateral CoM weight (qp.w_com_y 0.1: 3.7;
# also only in single support, a patch not kept: 3.6; 0: 3.6), the footstep-optimizing MPC
# (optimize_footsteps: 4.2, with w_com_y 0.1: 3.7), a stiffer CoM height (qp.w_com_z 10: 5.1;
# with w_com_y 0.1: 3.7), w_angular_momentum 0.5 (3.7), 0.4 s transfers with a 0.8 s first one
# at 0.15 m/s (4.7), the 5 cm re-planning deadband (3.7). Not in the CI suite.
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
  sim_bridge: {}
  wbc:
    qp: {friction: 0.9, cop_margin: 0.002, torque_weight_joints: [LAnkLat, RAnkLat], torque_weights: [1.0, 1.0]}   # [-], [m] the CoP bound: 16 of the 20 mm
  footstep_planner:
    footsteps: &footsteps {half_foot_distance: 0.175, foot_rectangle: [-0.16, 0.16, 0.0, 0.02]}   # [m] L (§3.3.2); the narrow soles (origin on the inner edge)
  mpc_planner:
    walking:
      footsteps: *footsteps
      mpc: {zmp_weight_y: 100.0, zmp_margin: 0.004}   # γ_y [1/m^2] >> γ_x = 1; [m] of the 2 cm
      replanning: {strategy: event, threshold_x: 0.02, threshold_y: 0.02}   # [m]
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
