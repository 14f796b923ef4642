# Stand still for 5 s on flat ground: the smallest closed loop (sim bridge + standing controller).
name: stand
description: lower body stands 5 s in lockstep; pelvis within 2 cm of its start, no fall, all topics at rate
robot:
  variant: lower_body
duration: 5.0                    # [s] sim time
mode: lockstep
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
