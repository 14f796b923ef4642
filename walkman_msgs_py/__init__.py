"""walkman's ROS 2 contract: topic names, types, frames, QoS, conversions and validation.

`records` (numpy only) is the shared vocabulary; `topics`, `frames` the table and conventions;
`conversions`, `qos`, `time`, `params`, `sync`, `validation` need the ROS message packages.
"""
