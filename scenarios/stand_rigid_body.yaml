# stand.yaml on the second driver: Pinocchio rigid-body dynamics with penalty contacts, no MuJoCo
# (walkman_sim_bridge/rigid_body_driver/). Apart from name and description, `driver:` is the only change.
name: stand_rigid_body
description: stand.yaml on the rigid-body (non-MuJoCo) driver; same criteria
robot:
  variant: lower_body
duration: 5.0                    # [s] sim time
mode: lockstep
driver: rigid_body               # mujoco (default) | rigid_body: the only change (docs/driver.md)
physics: {rate: 1000, control_rate: 1000}
terrain:
  - {type: flat}
nodes:
  sim_bridge: {}
  standing_controller: {}
fall: {rule: pelvis_height_below, threshold: 0.5}   # [m], ground truth
criteria:
  - {metric: duration_reached}
  - {metric: pelvis_height_deviation, max: 0.02}     # [m]
  - {metric: message_count, topic: /robot_description, min: 1}
  - {metric: topic_rate, topic: /clock, min: 990}    # [Hz] sim time; nominal 1 kHz
  - {metric: topic_rate, topic: /joint_states, min: 990}
  - {metric: topic_rate, topic: /imu, min: 990}
  - {metric: topic_rate, topic: /l_foot_ft, min: 990}
  - {metric: topic_rate, topic: /r_foot_ft, min: 990}
  - {metric: topic_rate, topic: /ground_truth/odom, min: 990}
  - {metric: topic_rate, topic: /joint_command, min: 990}
