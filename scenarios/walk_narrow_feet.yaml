# Walking on the thesis' narrow feet (§3.3.2): soles of 0.32 x 0.02 m, feet 2L = 0.35 m apart, a
# high weight on zero ankle-roll torque (qp.torque_weight_joints; with the default weights WALK-MAN
# does not even stand on these soles: tests/unit/test_wbc_narrow_feet.py) and a low lateral CoM
# weight (qp.w_com_y) in the wbc. The thesis also plans a lower CoM (~0.76 m) and γ_y >> γ_x; here
# the CoM is planned at the standing 0.92 m and γ_y = γ_x (see below).
# NOT PASSING YET: WALK-MAN falls. Measured on 2026-12-23 with this file: it walks 0.72 m, then
# falls at 5.7 s, or in some runs at 5.0 s (runs differ in the last bits from the MPC's first
# solves, as tests/scenarios/test_walking_scenarios.py notes, and a fall amplifies that; the fall
# times below are one run each). A 2 cm sole gives the ankle roll almost no moment: in single
# support the lateral CoM can only move as the LIPM makes it over the sole's line, and in double
# support the ZMP moves only by shifting f_z from one foot to the other. The recordings show:
# - the force distribution task (5.18, qp.w_force) pulls each foot's f_z to its CoM-distance share,
#   which holds the double-support ZMP under the CoM: with the default w_force 2 (and γ_y 100) the
#   first weight shift lagged its plan (+0.03 m at lift-off for +0.08) and WALK-MAN fell at the
#   first step (3.7 s); with w_force 0 the shift follows the plan;
# - with the thesis' γ_y = 100 (mpc.zmp_weight_y) the double-support ZMP follows its reference and
#   the lateral CoM has no feedback: the CoM reached the second stance foot too fast and passed it
#   (4.5 s);
# - in single support the QP's f_z swings 360-1010 N (m g = 840 N) and the CoM rises 2.5-3.5 cm
#   above its reference (likely because the CoP bound |m_x| <= (w/2) f_z ties roll moment to f_z);
# - at the third step the left stance foot turns (foot_spin 0.38 rad) and its CoP leaves its line.
# Also tried, from this file (fall at [s]): optimize_footsteps (5.3), w_force 0.3 (4.7), γ_y 10
# (4.9); with w_force 2 and γ_y 100: the lateral CoM weight at w_com with 2 cm re-planning (5.3;
# in single support only, a patch not kept: 3.6), with also qp.w_com_z 10 (5.1), optimize_footsteps
# (4.2), w_angular_momentum 0.5 (3.7), 0.4 s transfers with a 0.8 s first one at 0.15 m/s (4.7).
# Not in the CI suite.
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
  sim_bridge: {command_delay: 0}   # the tries below ran without the walking graph's 1-tick delay (not passing either way)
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
