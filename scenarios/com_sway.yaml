# CoM sway 5 cm sideways at 0.5 Hz under the whole-body QP: the wbc's own stance reference (after the
# 1.5 s stance transition, amplitude ramped in over 1 s); tests/unit/control/wbc/test_wbc_closed_loop.py
# runs the same in process.
name: com_sway
description: lower body sways its CoM +-5 cm laterally at 0.5 Hz under the whole-body QP
robot:
  variant: lower_body
duration: 8.0                    # [s] sim time
mode: lockstep
physics: {rate: 1000, control_rate: 1000}
terrain:
  - {type: flat}
nodes:
  sim_bridge: {}
  wbc:
    sway_amplitude: [0.0, 0.05, 0.0]   # [m]
    sway_frequency: 0.5                # [Hz]
fall: {rule: pelvis_height_below, threshold: 0.5}
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_height_deviation, after: 2.0, max: 0.01}    # [m]
  - {metric: com_drift, after: 1.5, min: 0.045, max: 0.06}      # [m] it sways 5 cm, no more
  - {metric: com_drift, after: 1.5, source: ground_truth, min: 0.045, max: 0.06}  # [m] true CoM
  - {metric: topic_rate, topic: /joint_command, min: 990}     # [Hz] lockstep: one per tick, all recorded
  - {metric: cop_outside_sole, max: 0.001}                     # [m] measured CoP of a loaded foot (f_z > 50 N) in its sole; 1 mm: contact-point numerics
  - {metric: friction_ratio, max: 0.6}                        # [-] measured |f_t|/f_z of a loaded foot within the QP's mu
  - {metric: torque_limit_ratio, max: 1.0}                    # [-] measured joint torques within limits
  - {metric: com_tracking_rms, after: 2.0, axis: y, max: 0.01}  # [m] RMS of estimated - desired CoM
  - {metric: com_tracking_rms, after: 2.0, axis: y, source: ground_truth, max: 0.01}  # [m] true - desired CoM
  - {metric: min_foot_force, after: 1.0, min: 1.0}            # [N] no foot lifts
