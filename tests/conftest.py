"""Settings of the whole test session."""

import os

import pytest

# rosidl's Python messages check field types only with ROS_PYTHON_CHECK_FIELDS=1 (Jazzy's default
# is off). Unchecked, an int in a float64 field is serialized from the int object's memory: 0
# came out as 0.0 on Python 3.11 and as 5e-324 on 3.12. Checked, the tests (and the nodes they
# start, which inherit the environment) fail on such an assignment instead.
os.environ.setdefault("ROS_PYTHON_CHECK_FIELDS", "1")


def pytest_sessionstart(session) -> None:  # noqa: ANN001
    """Start from a /dev/shm without dead processes' Fast DDS files (killed runs before this one
    left them; a writer meeting such a port stalled ~334 ms). Only here, before any participant
    of the session exists (see walkman_locomotion/tools/shm_cleanup.py)."""
    from walkman_locomotion.tools.shm_cleanup import remove_zombie_segments

    remove_zombie_segments()


_ZOMBIES = pytest.StashKey[list]()  # (test id, files removed after it)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item, nextitem):  # noqa: ANN001, ANN201
    """After each test (its fixtures gone), remove the zombies its killed nodes left, if no
    participant is alive then (module fixtures may keep one: then after a later test)."""
    yield
    from walkman_locomotion.tools.shm_cleanup import remove_zombie_segments

    removed = remove_zombie_segments(only_when_idle=True)
    if removed:
        item.config.stash.setdefault(_ZOMBIES, []).append((item.nodeid, len(removed)))


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:  # noqa: ANN001
    """How many dead participants' Fast DDS files were removed between tests, and after which."""
    cleaned = config.stash.get(_ZOMBIES, [])
    if cleaned:
        terminalreporter.write_line(
            f"Fast DDS files of killed processes removed after {len(cleaned)} tests "
            f"({sum(n for _, n in cleaned)} files): "
            + ", ".join(f"{nodeid.rsplit('/', 1)[-1]} ({n})" for nodeid, n in cleaned[:8])
            + (" ..." if len(cleaned) > 8 else "")
        )
