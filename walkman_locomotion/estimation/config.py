"""Configuration of the base-state estimator (IMU + leg odometry, F/T contacts)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from walkman_locomotion.exceptions import ConfigError


@dataclass(frozen=True)
class EstimatorConfig:
    """Base-state estimator: IMU orientation + leg odometry, contacts from F/T with hysteresis."""

    contact_on_force: float = 80.0  # [N] normal force above which a foot becomes in contact
    contact_off_force: float = 30.0  # [N] below which it leaves contact
    velocity_cutoff: float = 0.0  # [Hz] first-order low-pass on the leg-odometry velocity, 0 = off
    use_ground_truth: bool = False  # take /ground_truth/odom instead (simulation debugging only)

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, its value and the range)."""
        _nonnegative("contact_off_force", self.contact_off_force)
        _nonnegative("velocity_cutoff", self.velocity_cutoff)
        if self.contact_on_force <= self.contact_off_force:
            raise ConfigError(
                f"contact_on_force={self.contact_on_force} must exceed "
                f"contact_off_force={self.contact_off_force} (hysteresis)"
            )


def _nonnegative(name: str, value: float) -> None:
    if not (math.isfinite(value) and value >= 0.0):
        raise ConfigError(f"{name}={value}: expected a finite number >= 0")


__all__ = ["EstimatorConfig"]
