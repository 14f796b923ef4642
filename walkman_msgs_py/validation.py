"""Boundary checks of incoming data: finite, shaped, in range -> ContractError (STYLE P10)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import (
    SIDES,
    FootstepCorrectionRecord,
    JointCommandRecord,
    JointStateRecord,
    VelocityCommandRecord,
)


def check_finite(name: str, values: np.ndarray) -> None:
    """Raise ContractError if any entry of `values` is NaN or infinite."""
    a = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(a)):
        bad = np.flatnonzero(~np.isfinite(a.ravel()))
        raise ContractError(
            f"{name}: non-finite values at indices {bad.tolist()}, expected finite numbers"
        )


def check_shape(name: str, values: np.ndarray, n: int) -> None:
    """Raise ContractError unless `values` has shape (n,)."""
    if np.shape(values) != (n,):
        raise ContractError(f"{name}: shape {np.shape(values)}, expected ({n},)")


def reorder(names_in: Sequence[str], names_out: Sequence[str]) -> np.ndarray:
    """Index array mapping message order to model order; ContractError naming missing joints."""
    index = {n: i for i, n in enumerate(names_in)}
    missing = [n for n in names_out if n not in index]
    if missing:
        raise ContractError(f"joints {missing} missing; received {list(names_in)}")
    return np.array([index[n] for n in names_out], dtype=int)


def validate_joint_state(rec: JointStateRecord) -> None:
    """Finite positions/velocities/torques of matching lengths."""
    n = len(rec.names)
    for field in ("q", "v", "tau"):
        check_shape(f"joint_states.{field}", getattr(rec, field), n)
        check_finite(f"joint_states.{field}", getattr(rec, field))


def validate_joint_command(
    rec: JointCommandRecord,
    names: Sequence[str],
    effort_limit: np.ndarray | None = None,
    max_gain: float = 1e5,
) -> JointCommandRecord:
    """Check a joint command against the model and return it reordered to `names`.

    Args:
        rec: the received command.
        names: the model's joint names (driver order).
        effort_limit: (n,) torque limits [N m]; tau_ref beyond 10x the limit is rejected as absurd.
        max_gain: gains above this are rejected.

    Raises:
        ContractError: unknown/missing joints, mismatched lengths, non-finite values, negative or
            absurd gains.
    """
    m = len(rec.names)
    for field in ("q_ref", "v_ref", "tau_ref", "kp", "kd"):
        check_shape(f"joint_command.{field}", getattr(rec, field), m)
        check_finite(f"joint_command.{field}", getattr(rec, field))
    idx = reorder(rec.names, names)
    kp, kd = rec.kp[idx], rec.kd[idx]
    if np.any(kp < 0) or np.any(kd < 0) or np.any(kp > max_gain) or np.any(kd > max_gain):
        raise ContractError(f"joint_command gains must be in [0, {max_gain}]; got kp {kp}, kd {kd}")
    tau = rec.tau_ref[idx]
    if effort_limit is not None and np.any(np.abs(tau) > 10 * np.asarray(effort_limit)):
        raise ContractError(
            f"joint_command.tau_ref {tau} beyond 10x the torque limits {effort_limit}"
        )
    return JointCommandRecord(rec.t, tuple(names), rec.q_ref[idx], rec.v_ref[idx], tau, kp, kd)


class JointCommandValidator:
    """`validate_joint_command` for one model at the control rate.

    The reorder index is cached per received name order and the five arrays are checked in one
    pass; on any failure the slow path runs to produce its message.
    """

    def __init__(
        self, names: Sequence[str], effort_limit: np.ndarray | None = None, max_gain: float = 1e5
    ) -> None:
        """Build for the driver's joint `names`, their torque limits (n,) [N m] and the gain cap."""
        limit = None if effort_limit is None else np.asarray(effort_limit, dtype=float)
        self.names = tuple(names)
        self.effort_limit = limit
        self.max_gain = max_gain
        self._tau_bound = None if limit is None else 10.0 * limit
        self._received: tuple[str, ...] | None = None
        self._index: np.ndarray | None = None  # None: received in `names`' order

    def __call__(self, rec: JointCommandRecord) -> JointCommandRecord:
        """The command reordered to `names`; ContractError as `validate_joint_command`."""
        if rec.names is not self._received and rec.names != self._received:
            index = reorder(rec.names, self.names)
            same = len(rec.names) == len(index) and bool((index == np.arange(len(index))).all())
            self._index, self._received = (None if same else index), rec.names
        try:
            stacked = np.stack([rec.q_ref, rec.v_ref, rec.tau_ref, rec.kp, rec.kd])
        except ValueError:
            stacked = None
        if (
            stacked is not None
            and stacked.shape == (5, len(rec.names))
            and stacked.size
            and np.isfinite(stacked).all()
        ):
            out = stacked if self._index is None else stacked[:, self._index]
            gains = out[3:]
            if (
                gains.min() >= 0.0
                and gains.max() <= self.max_gain
                and (self._tau_bound is None or (np.abs(out[2]) <= self._tau_bound).all())
            ):
                return JointCommandRecord(rec.t, self.names, out[0], out[1], out[2], out[3], out[4])
        return validate_joint_command(rec, self.names, self.effort_limit, self.max_gain)


def validate_velocity_command(rec: VelocityCommandRecord) -> None:
    """Raise ContractError for NaN or infinite velocity commands.

    Range clamping is the planner's.
    """
    for name in ("vx", "vy", "wz"):
        value = getattr(rec, name)
        if not math.isfinite(value):
            raise ContractError(f"cmd_vel.{name} = {value}, expected a finite number")


def validate_footstep_correction(rec: FootstepCorrectionRecord) -> None:
    """Raise ContractError for a correction with a bad side, non-finite values or a zero quaternion.

    Reach is the footstep planner's (it clamps the pose to the reachable box).
    """
    if rec.side not in SIDES:
        raise ContractError(
            f"footstep_correction.side = {rec.side}, expected LEFT (0) or RIGHT (1)"
        )
    for name in ("t", "plan_t", "duration_change"):
        value = getattr(rec, name)
        if not math.isfinite(value):
            raise ContractError(f"footstep_correction.{name} = {value}, expected a finite number")
    check_shape("footstep_correction.pose.position", rec.pose.position, 3)
    check_shape("footstep_correction.pose.quat", rec.pose.quat, 4)
    check_finite("footstep_correction.pose.position", rec.pose.position)
    check_finite("footstep_correction.pose.quat", rec.pose.quat)
    if not float(np.linalg.norm(rec.pose.quat)) > 1e-9:
        raise ContractError(
            f"footstep_correction.pose.quat = {rec.pose.quat}, expected a non-zero quaternion"
        )
