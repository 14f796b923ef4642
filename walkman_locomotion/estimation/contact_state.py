"""Foot contact from the ankle F/T sensors: normal force with hysteresis thresholds."""

from __future__ import annotations

from walkman_locomotion.exceptions import ConfigError


class ContactDetector:
    """Per foot: in contact above `on_force`, out of contact below `off_force`, else unchanged.

    Attributes:
        on_force, off_force: thresholds [N] (on > off).
        contact: (left, right) current state.
    """

    on_force: float
    off_force: float
    contact: tuple[bool, bool]

    def __init__(self, on_force: float, off_force: float) -> None:
        """Thresholds [N]; the first `update` decides from `on_force` alone."""
        if on_force <= off_force:
            raise ConfigError(f"on_force={on_force} must exceed off_force={off_force}")
        self.on_force, self.off_force = on_force, off_force
        self.contact = (False, False)

    def update(self, normal_forces: tuple[float, float]) -> tuple[bool, bool]:
        """New contact state from the (left, right) normal forces [N] along the sole normals."""
        (f_l, f_r), (was_l, was_r) = normal_forces, self.contact
        self.contact = (
            bool(f_l > self.on_force or (was_l and f_l >= self.off_force)),
            bool(f_r > self.on_force or (was_r and f_r >= self.off_force)),
        )
        return self.contact

    def reset(self) -> None:
        """Forget the state (both feet out of contact)."""
        self.contact = (False, False)
