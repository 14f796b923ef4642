"""What a user runs on a recorded run, and maintenance commands.

- `replay`: republish a run on ROS 2 with its timing (`walkman replay`).
- `rerun`: one node open loop on a run's inputs with changed parameters (`walkman rerun`).
- `report/`: plots and the Markdown report (`walkman plot`, `report.md`).
- `shm_cleanup`: Fast DDS' shared-memory leftovers (`walkman shm-clean`).
- `parameters_doc`: writes docs/parameters.md from the nodes' configurations.
"""
