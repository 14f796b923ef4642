"""Touch-downs before the schedule's: a descending swing foot the F/T finds loaded is a contact.

Walking blindly up a step (thesis §3.3.1: the planners assume flat ground), the swing foot meets
the ground before its planned touch-down. From the tick its force sensor says contact (the
estimator's hysteresis) while its reference is descending, the QP treats it as a contact (no slip,
wrench allowed) instead of pushing it on towards the planned height, until the schedule's own
touch-down makes it one.
"""

from __future__ import annotations

import dataclasses

from walkman_locomotion.control.wbc.tasks import WbcTargets


class EarlyTouchdown:
    """Per swing: latched once the foot lands early, released when the schedule has it in contact.

    Attributes:
        landed: (left, right) swing feet that touched down before their schedule.
        new: the sides (0 left, 1 right) that landed early at the last `apply` (for a log line).
    """

    def __init__(self) -> None:
        """No foot landed early."""
        self.landed = [False, False]
        self.new: list[int] = []

    def apply(self, targets: WbcTargets, sensed: tuple[bool, bool]) -> WbcTargets:
        """The targets with early-landed swing feet as contacts.

        Args:
            targets: the tick's targets (contact flags of the schedule).
            sensed: (left, right) contact from the foot F/T sensors.
        """
        landed, self.new = self.landed, []
        for i in (0, 1):
            if targets.contact[i]:
                landed[i] = False
            elif sensed[i] and targets.feet[i].velocity[2] < 0.0 and not landed[i]:
                landed[i] = True
                self.new.append(i)
        if not (landed[0] or landed[1]):
            return targets
        contact = (targets.contact[0] or landed[0], targets.contact[1] or landed[1])
        return dataclasses.replace(targets, contact=contact)


__all__ = ["EarlyTouchdown"]
