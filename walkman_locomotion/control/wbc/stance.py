"""What the whole-body controller tracks without a reference: the initial stance, held.

The feet stay where they stood, the pelvis is kept upright with the feet's mean yaw, and the CoM
moves from where it started to above the centre of the two sole rectangles, at its initial height,
along a quintic smoothstep; then it stays there or, if configured, sways about it
(A r(t) sin(2 pi f t) per axis, the amplitude ramped in by another smoothstep).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from walkman_locomotion.control.wbc.tasks import WbcTargets
from walkman_msgs_py.frames import quat_xyzw_to_matrix
from walkman_msgs_py.records import EstimatedStateRecord, FootTarget, Pose


def smoothstep(tau: float, duration: float) -> tuple[float, float, float]:
    """Quintic 0 -> 1 over tau in [0, 1], zero end velocity and acceleration: s, ds/dt, d2s/dt2.

    Args:
        tau: normalised time t / duration (clamped to [0, 1]).
        duration: [s] (<= 0: already at 1).
    """
    if tau >= 1.0 or duration <= 0.0:
        return 1.0, 0.0, 0.0
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2 / duration
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / duration**2
    return s, ds, dds


class StanceHold:
    """The held stance, started from an estimate.

    Attributes:
        targets: the final stance targets (CoM over the feet centre, feet fixed, pelvis upright).
        t0: start time [s].
        p_com0: CoM at the start [m], (3,).
    """

    targets: WbcTargets
    t0: float
    p_com0: np.ndarray

    def __init__(
        self,
        estimate: EstimatedStateRecord,
        centers_local: tuple[np.ndarray, np.ndarray],
        q_posture: np.ndarray,
        transition: float,
        sway_amplitude: tuple[float, ...] = (0.0, 0.0, 0.0),
        sway_frequency: float = 0.5,
        sway_ramp: float = 1.0,
    ) -> None:
        """Build from the first estimate.

        Args:
            estimate: the estimated state at the start (odom).
            centers_local: sole rectangle centres in the sole frames [m].
            q_posture: joint posture reference [rad], (nj,).
            transition: [s] time to bring the CoM over the feet centre.
            sway_amplitude: [m] (3,) CoM sway amplitude per axis after the transition (0: none).
            sway_frequency: [Hz].
            sway_ramp: [s] amplitude ramp-in.
        """
        soles = estimate.soles
        rotations = [quat_xyzw_to_matrix(s.quat) for s in soles]
        centers = [
            R @ c + s.position for R, c, s in zip(rotations, centers_local, soles, strict=True)
        ]
        p_com = np.array(
            [
                0.5 * (centers[0][0] + centers[1][0]),
                0.5 * (centers[0][1] + centers[1][1]),
                estimate.p_com[2],
            ]
        )
        yaws = [math.atan2(R[1, 0], R[0, 0]) for R in rotations]
        yaw = math.atan2(sum(math.sin(y) for y in yaws), sum(math.cos(y) for y in yaws))
        left, right = (FootTarget(Pose(s.position.copy(), s.quat.copy())) for s in soles)
        self.targets = WbcTargets(
            p_com,
            np.zeros(3),
            np.zeros(3),
            pin.rpy.rpyToMatrix(0.0, 0.0, yaw),
            (left, right),
            (True, True),
            q_posture,
            p_com * np.array([1.0, 1.0, 0.0]),
        )
        self.t0, self.p_com0 = estimate.t, estimate.p_com.copy()
        self._transition, self._ramp, self._frequency = transition, sway_ramp, sway_frequency
        self._amplitude = np.asarray(sway_amplitude, dtype=float)
        self._sway = bool(np.any(self._amplitude != 0.0))

    def at(self, t: float) -> WbcTargets:
        """The targets at time t [s]."""
        stance = self.targets
        elapsed = t - self.t0
        if elapsed < self._transition:
            s, ds, dds = smoothstep(elapsed / self._transition, self._transition)
            delta = stance.p_com - self.p_com0
            return self._with_com(self.p_com0 + s * delta, ds * delta, dds * delta)
        if not self._sway:
            return stance
        ts = elapsed - self._transition
        r, dr, ddr = smoothstep(ts / self._ramp if self._ramp > 0 else 1.0, self._ramp)
        w = 2.0 * math.pi * self._frequency
        sin, cos = math.sin(w * ts), math.cos(w * ts)
        a = self._amplitude
        return self._with_com(
            stance.p_com + a * (r * sin),
            a * (dr * sin + r * w * cos),
            a * (ddr * sin + 2 * dr * w * cos - r * w * w * sin),
        )

    def _with_com(self, p: np.ndarray, v: np.ndarray, a: np.ndarray) -> WbcTargets:
        s = self.targets
        return WbcTargets(p, v, a, s.R_base, s.feet, s.contact, s.q_posture, s.p_zmp)


__all__ = ["StanceHold", "smoothstep"]
