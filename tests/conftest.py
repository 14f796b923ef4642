"""Settings of the whole test session."""

import os

# rosidl's Python messages check field types only with ROS_PYTHON_CHECK_FIELDS=1 (Jazzy's default
# is off). Unchecked, an int in a float64 field is serialized from the int object's memory: 0
# came out as 0.0 on Python 3.11 and as 5e-324 on 3.12. Checked, the tests (and the nodes they
# start, which inherit the environment) fail on such an assignment instead.
os.environ.setdefault("ROS_PYTHON_CHECK_FIELDS", "1")


def pytest_sessionstart(session) -> None:  # noqa: ANN001
    """Start from a /dev/shm without dead processes' Fast DDS files (killed runs before this one
    left them; a writer meeting such a port stalled ~334 ms). Only here, before any participant
    of the session exists (see walkman_locomotion/orchestrator/shm_cleanup.py)."""
    from walkman_locomotion.orchestrator.shm_cleanup import remove_zombie_segments

    remove_zombie_segments()
