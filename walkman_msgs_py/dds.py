"""The graph's DDS settings: the Fast DDS profile every walkman node runs with.

`fastdds_profile.xml` (beside this file) shortens discovery announcements and writer heartbeats
(the figures are in the file); it sets no QoS, which stay the topic table's (`qos.py`). Nodes
started by the orchestrator get it through `environment`; to run a node of your own with the
same settings: ``export FASTRTPS_DEFAULT_PROFILES_FILE=$(python -m walkman_msgs_py.dds)``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

PROFILE = Path(__file__).with_name("fastdds_profile.xml")
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def environment(env: Mapping[str, str] | None = None) -> dict[str, str]:
    """The variables to add to `env` (default os.environ) so Fast DDS loads `PROFILE`.

    Empty when `env` already names a profile file: the user's choice wins.
    """
    env = os.environ if env is None else env
    if any(env.get(name) for name in PROFILE_VARIABLES):
        return {}
    return {"FASTRTPS_DEFAULT_PROFILES_FILE": str(PROFILE)}


if __name__ == "__main__":
    print(PROFILE)
