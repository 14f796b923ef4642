"""Test recorder: the real one, but it subscribes /joint_command only `LATE_S` s after the first
/clock message it records (the bridge's initial state: the run is about to start).

It stands for a recorder whose discovery of the controller is slow (seen in CI on a loaded
machine: the first 313 to 930 commands of a run were missing from the recording).
"""

import sys
import time

from walkman_locomotion.nodes import recorder_node as rn

LATE_S = 0.5  # [s] wall
LATE_TOPICS = {"/joint_command"}

_subscribe = rn.RecorderNode._subscribe
_discover = rn.RecorderNode.discover


def late_subscribe(self, name, *args):  # noqa: ANN001, ANN002, D103
    if name in LATE_TOPICS and not hasattr(self, "late_at"):
        self._known.add(name)  # discover() leaves it alone
        self.late = [*getattr(self, "late", []), (name, args)]
        return
    _subscribe(self, name, *args)


def late_discover(self):  # noqa: ANN001, D103 - runs in the main loop, every discovery_period
    if getattr(self, "late", None) and self.recorder.counts.get("/clock", 0) > 0:
        self.__dict__.setdefault("late_deadline", time.monotonic() + LATE_S)
        if time.monotonic() >= self.late_deadline:
            self.late_at = time.monotonic()
            for name, args in self.late:
                _subscribe(self, name, *args)
            self.late = []
            self.get_logger().info(f"subscribed late to {sorted(LATE_TOPICS)}")
    _discover(self)


rn.RecorderNode._subscribe = late_subscribe
rn.RecorderNode.discover = late_discover

if __name__ == "__main__":
    sys.exit(rn.main())
