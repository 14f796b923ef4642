# Thesis §5.3.2, balance with arms: the full-body WALK-MAN under the whole-body QP is pushed from
# behind on the pelvis. Tasks: CoM (highest weight), fixed upper-body configuration with low shoulder
# weights, pelvis upright, zero centroidal angular momentum, forces distributed by foot-CoM distance;
# the arms swing to help, the shoulders far more than the waist, elbows and neck
# (tests/unit/control/wbc/test_wbc_closed_loop.py).
name: balance_with_arms
description: full-body WALK-MAN pushed from behind (150 N x 0.2 s) balances with its arms under the whole-body QP
robot:
  variant: full_body
duration: 6.0                    # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000}
terrain:
  - {type: flat}
disturbances:
  - {t: 3.0, duration: 0.2, body: base_link, force: [150.0, 0.0, 0.0]}
nodes:
  sim_bridge: {}
  wbc:
    qp:
      w_com: 1.0                 # highest
      w_upper_body: 0.3          # fixed upper-body configuration (joint space)
      upper_body_kp: 200.0       # [1/s^2] ... held stiffly (an unmodelled push moves it otherwise)
      upper_body_kd: 28.0        # [1/s]
      w_shoulders: 0.001         # intentionally low: the shoulders help
      w_base: 0.5                # pelvis upright (world frame)
      w_angular_momentum: 0.05   # centroidal angular momentum to zero
      w_force: 2.0               # contact forces by foot-CoM distance
fall: {rule: pelvis_height_below, threshold: 0.5}
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_height_deviation, after: 2.0, max: 0.03}    # [m]
  - {metric: com_drift, after: 2.0, max: 0.08}                  # [m]
  - {metric: com_drift, after: 2.0, source: ground_truth, max: 0.08}  # [m] true CoM
  - {metric: topic_rate, topic: /joint_command, min: 990}     # [Hz] lockstep: one per tick, all recorded
  - {metric: cop_outside_sole, max: 0.001}                     # [m] measured CoP of a loaded foot (f_z > 50 N) in its sole; 1 mm: contact-point numerics
  - {metric: friction_ratio, max: 0.6}                        # [-] measured |f_t|/f_z of a loaded foot within the QP's mu
  - {metric: torque_limit_ratio, max: 1.0}                    # [-] measured joint torques within limits
  - {metric: joint_excursion, joints: '[LR]Sh.*', after: 2.5, min: 0.02}  # [rad] the shoulders move to balance (peak reported)
  - {metric: min_foot_force, after: 1.0, min: 1.0}            # [N] no foot lifts
