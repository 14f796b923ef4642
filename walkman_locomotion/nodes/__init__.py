"""The rclpy adapters of the graph (<= 150 lines each) and their shared `runtime`.

Each `*_node.py` declares its parameters (`parameters.py` and its algorithm's config), converts
messages to numpy, calls its algorithm and converts back; `planning_process.py` runs both
planners in one process; `runtime/` holds the lockstep, journal, polling and start-up plumbing.
"""
