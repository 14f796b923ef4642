"""Joint posture regularisation: a joint-space PD with per-joint weights and gains.

    [0, S, 0] X = kp (q_posture - q_j) - kd v_j

With the full body it is the thesis' "fixed configuration of the upper body" (§5.3.2): a high
weight (and stiff gains) on the upper-body joints except the shoulders, whose low weight and soft
gains let the arms help balance. Without a conflicting task the weights do not matter but the gains
do: an unmodelled push moves the joints and only the PD brings them back.
"""

from __future__ import annotations

import math

import numpy as np

from walkman_locomotion.control.wbc.tasks.task import Task, TaskContext, WbcTargets
from walkman_locomotion.exceptions import ConfigError


def per_joint(
    names: tuple[str, ...],
    default: float,
    upper: float,
    shoulders: float,
    upper_prefixes: tuple[str, ...],
    shoulder_prefixes: tuple[str, ...],
) -> np.ndarray:
    """Per-joint values (nj,) by group: shoulders, then other upper-body joints, then the default.

    Args:
        names: joint names.
        default: value of the joints in no group (the legs).
        upper: value of the joints whose name starts with one of `upper_prefixes`.
        shoulders: value of the joints whose name starts with one of `shoulder_prefixes` (first).
        upper_prefixes: name prefixes of the upper body.
        shoulder_prefixes: name prefixes of the shoulders.
    """

    def value(name: str) -> float:
        if name.startswith(shoulder_prefixes):
            return shoulders
        if name.startswith(upper_prefixes):
            return upper
        return default

    return np.array([value(n) for n in names], dtype=float)


def with_joints(
    names: tuple[str, ...],
    values: np.ndarray,
    joints: tuple[str, ...],
    new: tuple[float, ...],
    what: str,
) -> np.ndarray:
    """`values` (one per name) with those of `joints` replaced by `new` (config overrides).

    Raises:
        ConfigError: a name of `joints` is not in `names` (`what` names the parameter).
    """
    unknown = set(joints) - set(names)
    if unknown:
        raise ConfigError(f"{what} {sorted(unknown)}: not joints of the model")
    out = np.array(values, dtype=float)
    for name, value in zip(joints, new, strict=True):
        out[names.index(name)] = value
    return out


class PostureTask(Task):
    """One row per actuated joint."""

    def __init__(self, weights: np.ndarray, kp: np.ndarray | float, kd: np.ndarray | float) -> None:
        """Weights (nj,) [-]; gains [1/s^2], [1/s], per joint (nj,) or one for all."""
        self.name, self.dim, self.error = "posture", len(weights), 0.0
        self.kp = np.broadcast_to(np.asarray(kp, dtype=float), (len(weights),)).copy()
        self.kd = np.broadcast_to(np.asarray(kd, dtype=float), (len(weights),)).copy()
        self.sqrt_w = np.sqrt(np.asarray(weights, dtype=float))
        self._diag: tuple[np.ndarray, np.ndarray] | None = None

    def fill(self, ctx: TaskContext, targets: WbcTargets, A: np.ndarray, b: np.ndarray) -> None:  # noqa: N803
        """A is constant (a scaled selection of the joint accelerations); only b changes."""
        nj = self.dim
        if self._diag is None:  # the rows are constant: written once (nobody else writes them)
            A[:] = 0.0
            self._diag = (np.arange(nj), 6 + np.arange(nj))
            A[self._diag] = self.sqrt_w
            self._kp_w, self._kd_w = self.sqrt_w * self.kp, -self.sqrt_w * self.kd
            self._e = np.zeros(nj)
        e = np.subtract(targets.q_posture, ctx.q[7:], out=self._e)
        np.multiply(self._kd_w, ctx.v[6:], out=b)  # sqrt(w) (kp e - kd v)
        b += self._kp_w * e
        self.error = math.sqrt(e.dot(e) / nj)
