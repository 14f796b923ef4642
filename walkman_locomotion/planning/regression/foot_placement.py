"""Model-free foot placement by online linear regression (thesis ch. 2, eq. 2.2-2.5).

Raibert's law (2.2) places the foot at the neutral point plus a velocity feedback,

    x_f = ẋ T_s / 2 + k_x (ẋ − ẋ_d),                                         (2.2)

tuned once for the hopper as x_f = 0.092 ẋ + 0.03 (ẋ − ẋ_d) (2.5). The regression replaces the
fixed plane by a local one fitted to the last n steps,

    x_f = k0 + k1 ẋ + k2 Δẋ,   [k0 k1 k2]ᵀ = [1  Ẋ  ΔẊ]† X_f,                 (2.3)

where each stored sample is (ẋ, Δẋ, x_f) of one past step: the velocity at its touch-down, the
velocity change it produced (ẋ before minus ẋ after the step) and the placement used. To command,
Δẋ = ẋ − ẋ_d asks the next step to end at ẋ_d. k0 absorbs model errors such as a CoM offset. A new
sample enters the FIFO queue only if it is far enough from every stored one (2.4); the thresholds
are per component (ẋ, x_f, Δẋ).

The placement variable is whatever the robot uses (hopper: the hip-to-foot distance x_f [m],
biped §2.3-2.4: the touch-down angle θ_t [rad]); its threshold has its unit.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from walkman_locomotion.exceptions import ConfigError

# (ẋ [m/s], Δẋ [m/s], x_f [m]) rows 1-6 of Table 2.2 (hopper): the fit equals (2.5) at the start.
HOPPER_INITIAL_DATA: tuple[tuple[float, float, float], ...] = (
    (0.0, 1.0, 0.030),
    (1.0, 0.0, 0.092),
    (0.0, 0.0, 0.0),
    (0.0, 1.0, 0.030),
    (1.0, 0.0, 0.092),
    (0.0, 0.0, 0.0),
)
# (ẋ [m/s], Δẋ [m/s], θ_t [rad]) rows 1-6 of Table 2.4 (biped with soles, "chosen arbitrarily").
BIPED_INITIAL_DATA: tuple[tuple[float, float, float], ...] = (
    (1.0, 0.0, 0.400),
    (0.0, 1.0, 0.100),
    (0.0, 0.0, 0.0),
    (1.0, 0.0, 0.400),
    (0.0, 1.0, 0.100),
    (0.0, 0.0, 0.0),
)

ALL = "all"  # eq. (2.4) as written: every component differs from every stored one
ANY = "any"  # outside every stored sample's threshold box: some component differs from each


@dataclass(frozen=True)
class RegressionConfig:
    """Online regression parameters; defaults: the one-legged hopper of §2.2."""

    queue_size: int = 6  # n (6; 12 compared in Fig. 2-10)
    velocity_threshold: float = 0.05  # [m/s] ẋ^thd
    placement_threshold: float = 0.03  # [m] x_f^thd (biped: θ_t^thd 0.02 rad)
    change_threshold: float = 0.05  # [m/s] Δẋ^thd
    filter_mode: str = ANY  # ANY (distance from every sample) or ALL (eq. 2.4 read literally)
    initial_data: tuple[tuple[float, float, float], ...] = HOPPER_INITIAL_DATA  # (ẋ, Δẋ, x_f)

    def __post_init__(self) -> None:
        """Reject inconsistent values."""
        if self.queue_size < 3:
            raise ConfigError(
                f"queue_size must be >= 3 (three coefficients), got {self.queue_size}"
            )
        thresholds = (self.velocity_threshold, self.placement_threshold, self.change_threshold)
        if min(thresholds) < 0.0:
            raise ConfigError(f"thresholds must be >= 0, got {thresholds}")
        if self.filter_mode not in (ALL, ANY):
            raise ConfigError(f"filter_mode must be {ALL!r} or {ANY!r}, got {self.filter_mode!r}")
        rows = self.initial_data
        if any(len(row) != 3 for row in rows) or len(rows) > self.queue_size:
            raise ConfigError(
                f"initial_data: at most {self.queue_size} rows (ẋ, Δẋ, x_f), got "
                f"{self.initial_data}"
            )

    @classmethod
    def biped(cls, queue_size: int = 6) -> RegressionConfig:
        """§2.3-2.4: θ_t as the placement, thresholds 0.05 m/s, 0.02 rad, 0.05 m/s, Table 2.4."""
        return cls(queue_size=queue_size, placement_threshold=0.02, initial_data=BIPED_INITIAL_DATA)


def raibert_placement(
    velocity: float, velocity_desired: float, stance_time: float, gain: float
) -> float:
    """Eq. (2.2): x_f = ẋ T_s / 2 + k_x (ẋ − ẋ_d) [m] (ẋ [m/s], T_s [s], k_x [s])."""
    return 0.5 * velocity * stance_time + gain * (velocity - velocity_desired)


def tuned_hopper_placement(velocity: float, velocity_desired: float) -> float:
    """Eq. (2.5), the hopper's tuned fixed law: x_f = 0.092 ẋ + 0.03 (ẋ − ẋ_d) [m]."""
    return raibert_placement(velocity, velocity_desired, 2.0 * 0.092, 0.03)


class FootPlacementRegression:
    """Eq. (2.3)-(2.4): a FIFO queue of step samples and the plane fitted to it.

    Attributes:
        config: the parameters.
        coefficients: (k0, k1, k2) of the current plane, (3,).
    """

    config: RegressionConfig
    coefficients: np.ndarray
    _queue: deque[tuple[float, float, float]]

    def __init__(self, config: RegressionConfig | None = None) -> None:
        """Start from the configured initial data (Table 2.2 by default)."""
        cfg = config or RegressionConfig()
        queue: deque[tuple[float, float, float]] = deque(cfg.initial_data, maxlen=cfg.queue_size)
        self.config, self._queue = cfg, queue
        self.coefficients = self._fit()

    @property
    def samples(self) -> np.ndarray:
        """The queue, oldest first: rows (ẋ, Δẋ, x_f), (m, 3)."""
        return np.array(self._queue, dtype=float).reshape(-1, 3)

    def placement(self, velocity: float, velocity_desired: float) -> float:
        """Eq. (2.3): x_f = k0 + k1 ẋ + k2 (ẋ − ẋ_d), the placement for the next step."""
        k0, k1, k2 = self.coefficients
        return float(k0 + k1 * velocity + k2 * (velocity - velocity_desired))

    def accepts(self, velocity: float, velocity_change: float, placement: float) -> bool:
        """Eq. (2.4): whether a sample is far enough from every stored one."""
        if not self._queue:
            return True
        stored = self.samples
        cfg = self.config
        far = np.abs(stored - np.array([velocity, velocity_change, placement])) > np.array(
            [cfg.velocity_threshold, cfg.change_threshold, cfg.placement_threshold]
        )
        if cfg.filter_mode == ALL:
            return bool(np.all(far))
        return bool(np.all(np.any(far, axis=1)))

    def record(self, velocity: float, velocity_after: float, placement: float) -> bool:
        """Store one completed step if (2.4) admits it and refit (2.3).

        Args:
            velocity: ẋ at the step's touch-down [m/s].
            velocity_after: ẋ at the next touch-down [m/s].
            placement: the placement used for the step.

        Returns:
            True when the sample entered the queue (the oldest leaving a full queue).
        """
        sample = (float(velocity), float(velocity) - float(velocity_after), float(placement))
        if not all(np.isfinite(sample)) or not self.accepts(*sample):
            return False
        self._queue.append(sample)
        self.coefficients = self._fit()
        return True

    def _fit(self) -> np.ndarray:
        """[k0 k1 k2]ᵀ = [1 Ẋ ΔẊ]† X_f (minimum-norm least squares)."""
        data = self.samples
        if data.shape[0] == 0:
            return np.zeros(3)
        design = np.column_stack([np.ones(data.shape[0]), data[:, 0], data[:, 1]])
        result: np.ndarray = np.linalg.pinv(design) @ data[:, 2]
        return result
