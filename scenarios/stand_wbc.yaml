# Stand 30 s under the whole-body torque controller (thesis §5.3 + App. A), no planner: the wbc holds
# the initial stance (CoM moved over the feet centre in 1.5 s, feet fixed, pelvis upright).
name: stand_wbc
description: lower body stands 30 s under the whole-body QP (no reference); pelvis and CoM still
robot:
  variant: lower_body
duration: 30.0                   # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000}
terrain:
  - {type: flat}
nodes:
  sim_bridge: {}
  wbc: {}
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_height_deviation, after: 2.0, max: 0.01}    # [m] < 1 cm
  - {metric: com_drift, after: 2.0, max: 0.01}                  # [m] estimated CoM, < 1 cm
  - {metric: com_drift, after: 2.0, source: ground_truth, max: 0.01}  # [m] true CoM (ground-truth pelvis + encoders)
  - {metric: topic_rate, topic: /joint_command, min: 990}        # [Hz] sim time
  - {metric: topic_rate, topic: /wbc/diagnostics, min: 990}
  - {metric: topic_rate, topic: /estimated_state, min: 990}
  - {metric: cop_outside_sole, max: 0.001}                     # [m] measured CoP of a loaded foot (f_z > 50 N) in its sole; 1 mm: contact-point numerics
  - {metric: friction_ratio, max: 0.6}                        # [-] measured |f_t|/f_z of a loaded foot within the QP's mu
  - {metric: torque_limit_ratio, max: 1.0}                    # [-] measured joint torques within limits
  - {metric: min_foot_force, after: 1.0, min: 1.0}            # [N] no foot lifts
  - {metric: foot_slip, max: 0.003}                           # [m]
