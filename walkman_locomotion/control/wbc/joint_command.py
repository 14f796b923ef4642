"""Joint-level command of the thesis' App. A (Eq. A.1 with K_i = 0).

    tau = tau_ref + K_p (q_ref - q) + K_d (q_dot_ref - q_dot)

tau_ref is the QP's torque (the dominant feed-forward, plus compensation of the joints' viscous
damping, which the rigid-body model leaves out); q_ref and q_dot_ref are integrated from the QP's
joint accelerations over one control period, starting from

    q_0 = q_ref,prev + beta (q - q_ref,prev),   v_0 = v_ref,prev + beta (q_dot - v_ref,prev),

so beta = `reset_gain` = 1 integrates from the measured state every tick (the thesis: "integrated
from the optimized joint accelerations and the current joint positions and velocities") and
beta < 1 lets the reference drift towards the measurement more slowly. |q_ref - q| is clipped.
"""

from __future__ import annotations

import numpy as np

from walkman_locomotion.control.wbc.config import JointCommandConfig
from walkman_msgs_py.records import JointCommandRecord


class JointCommandIntegrator:
    """Turns the QP's (q_ddot, tau) into the App. A command, holding the integrated reference.

    Attributes:
        config: gains, period and reset gain.
        names: joint names (model order).
        damping: viscous joint damping compensated in tau_ref [N m s/rad], (n,).
    """

    config: JointCommandConfig
    names: tuple[str, ...]
    damping: np.ndarray

    def __init__(
        self, config: JointCommandConfig, names: tuple[str, ...], damping: np.ndarray | None = None
    ) -> None:
        """Config, joint names, and optionally the joints' viscous damping (n,) [N m s/rad]."""
        n = len(names)
        self.config, self.names = config, names
        self.damping = np.zeros(n) if damping is None else np.asarray(damping, dtype=float).copy()
        self._kp = np.full(n, config.kp)
        self._kd = np.full(n, config.kd)
        self._q_ref: np.ndarray | None = None
        self._v_ref = np.zeros(n)
        self._last: JointCommandRecord | None = None

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Restart the reference at the measured state."""
        self._q_ref, self._v_ref = np.array(q, dtype=float), np.array(v, dtype=float)

    def command(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        a: np.ndarray,
        tau: np.ndarray,
        integrated: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    ) -> JointCommandRecord:
        """One tick's command.

        Args:
            t: stamp of the answered state [s].
            q: measured joint positions [rad], (n,).
            v: measured joint velocities [rad/s], (n,).
            a: joint accelerations of the QP [rad/s^2], (n,).
            tau: joint torques of the QP [N m], (n,).
            integrated: (q_ref, v_ref, tau_ref) this rule gives at reset_gain 1, computed by the
                caller (the compiled kernel: `WbcSolution.command`); used only at reset_gain 1.
        """
        c = self.config
        if self._q_ref is None:
            self.reset(q, v)
        beta, dt = c.reset_gain, c.dt
        if beta >= 1.0 and integrated is not None:  # this rule's result, computed by the caller
            q_ref, v_ref, tau_ref = integrated
        elif beta >= 1.0:  # the thesis: integrate from the measured state
            q_ref = q + dt * v + (0.5 * dt * dt) * a
            v_ref = v + dt * a
            tau_ref = tau + self.damping * v
        else:
            q0 = self._q_ref + beta * (q - self._q_ref)
            v0 = self._v_ref + beta * (v - self._v_ref)
            v_ref = v0 + dt * a
            q_ref = q0 + dt * v0 + (0.5 * dt * dt) * a
            np.clip(q_ref, q - c.max_position_error, q + c.max_position_error, out=q_ref)
            tau_ref = tau + self.damping * v
        self._q_ref, self._v_ref = q_ref, v_ref
        # the record's arrays are never written again by this class: no copies
        cmd = JointCommandRecord(t, self.names, q_ref, v_ref, tau_ref, self._kp, self._kd)
        self._last = cmd
        return cmd

    def hold(self, t: float, q: np.ndarray, v: np.ndarray) -> JointCommandRecord:
        """Safe command after a failed tick.

        The last feed-forward torque with a PD around the measured position and a zero velocity
        reference; pure joint damping if nothing was ever commanded.
        """
        c = self.config
        if self._last is None:
            return JointCommandRecord.damping(t, self.names, c.fallback_kd)
        self.reset(q, np.zeros_like(v))
        return JointCommandRecord(
            t,
            self.names,
            q.copy(),
            np.zeros_like(v),
            self._last.tau_ref.copy(),
            self._kp,
            np.full(len(self.names), max(c.kd, c.fallback_kd)),
        )

    def damp(self, t: float) -> JointCommandRecord:
        """Pure joint damping (after too many failures)."""
        return JointCommandRecord.damping(t, self.names, self.config.fallback_kd)


__all__ = ["JointCommandIntegrator"]
