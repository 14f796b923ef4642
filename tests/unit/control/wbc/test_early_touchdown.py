"""A descending swing foot the F/T finds loaded is a QP contact until its scheduled touch-down."""

from __future__ import annotations

import numpy as np

from walkman_locomotion.control.wbc.early_touchdown import EarlyTouchdown
from walkman_locomotion.control.wbc.tasks import WbcTargets
from walkman_msgs_py.records import FootTarget


def _targets(contact: tuple[bool, bool], left_vz: float) -> WbcTargets:
    """Right foot standing, left as given (swinging when contact[0] is False) moving at left_vz."""
    feet = (FootTarget(velocity=np.array([0.3, 0.0, left_vz, 0.0, 0.0, 0.0])), FootTarget())
    return WbcTargets(np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3), feet, contact, np.zeros(12))


def test_descending_loaded_swing_foot_is_a_contact_until_the_schedule_says_so() -> None:
    early = EarlyTouchdown()
    swing = (False, True)
    assert early.apply(_targets(swing, -0.2), (False, True)).contact == swing  # not loaded yet
    assert early.apply(_targets(swing, +0.2), (True, True)).contact == swing  # lifting off: no
    assert early.apply(_targets(swing, -0.2), (True, True)).contact == (True, True)  # landed
    assert early.new == [0]
    # latched for the rest of the swing, whatever the sensor and the reference do
    assert early.apply(_targets(swing, 0.0), (False, True)).contact == (True, True)
    assert early.new == []  # announced once
    # the schedule's touch-down, then the next swing of that foot starts afresh
    assert early.apply(_targets((True, True), 0.0), (True, True)).contact == (True, True)
    assert early.apply(_targets(swing, 0.3), (False, True)).contact == swing
    assert early.landed == [False, False]


def test_targets_untouched_without_an_early_touchdown() -> None:
    targets = _targets((False, True), -0.1)
    assert EarlyTouchdown().apply(targets, (False, True)) is targets
