"""Recordings: every run to one MCAP file (ROS 2 profile: CDR messages, ros2msg schemas).

- `recorder`: serialized messages in, a chunked MCAP out; merges the nodes' journals.
- `journal`: a node's own 1 kHz publications appended to a file, merged by the recorder.
- `mcap_io`: read and write ROS 2 MCAP files without rclpy (ours and rosbag2's).
- `run_reader`: a run's recording as topic times, counts and decoded messages; recovery.
- `tf_writer`: `/tf`, `/tf_static` and `/markers` from the recorded state (Foxglove).
"""
