# Standing under the whole-body QP, pushed on the pelvis: 150 N for 0.2 s from behind at 3 s, then
# from the side at 6 s. No stepping: the QP keeps the CoP in the soles (ankle + hip strategy).
name: push_stand
description: lower body standing under the whole-body QP withstands 150 N x 0.2 s pushes from behind and from the side
robot:
  variant: lower_body
duration: 9.0                    # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000}
terrain:
  - {type: flat}
disturbances:
  - {t: 3.0, duration: 0.2, body: base_link, force: [150.0, 0.0, 0.0]}   # [s], [s], [N] world
  - {t: 6.0, duration: 0.2, body: base_link, force: [0.0, 150.0, 0.0]}
nodes:
  sim_bridge: {}
  wbc:
    qp:
      min_normal_force: 100.0    # [N] the unloading foot keeps >= 100 N of lambda: no lift
fall: {rule: pelvis_height_below, threshold: 0.5}
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_height_deviation, after: 2.0, max: 0.02}    # [m]
  - {metric: com_drift, after: 2.0, max: 0.08}                  # [m] pushed, not toppled
  - {metric: com_drift, after: 2.0, source: ground_truth, max: 0.08}  # [m] true CoM
  - {metric: base_estimate_error, max: 0.01}                # [m] estimated vs true pelvis displacement through the pushes
  - {metric: topic_rate, topic: /joint_command, min: 990}     # [Hz] lockstep: one per tick, all recorded
  - {metric: cop_outside_sole, max: 0.001}                     # [m] measured CoP of a loaded foot (f_z > 50 N) in its sole; 1 mm: contact-point numerics
  - {metric: friction_ratio, max: 0.6}                        # [-] measured |f_t|/f_z of a loaded foot within the QP's mu
  - {metric: torque_limit_ratio, max: 1.0}                    # [-] measured joint torques within limits
  - {metric: min_foot_force, after: 1.0, min: 1.0}            # [N] no foot lifts
  - {metric: foot_slip, max: 0.003}                           # [m] no foot slips
