"""LIPM MPC with optimised footsteps (eq. 3.7-3.8): CoM jerks and the next footholds together.

Decision z = [U_x; U_y; ΔF_x; ΔF_y]: jerks (2N) and the offsets of up to n_F free footsteps from
their nominal positions (2 n_F). The ZMP reference is affine in the footholds,
P_ref,k(F) = P_ref,k(F_nom) + S_k ΔF (S_k: the stance sole in single support, the interpolation
weights of the two soles in double support), and the cost is eq. (3.7)

    α/2 ‖U‖² + β/2 ‖Ċ - Ċ_ref‖² + γ_a/2 ‖P_a - P_ref,a(F)‖² + w_T/2 (ξ_N - P_ref,N(F))²
        + δ/2 ‖F - F_nom‖²

subject to (eq. 3.8) the ZMP inside the nominal support polygon translated with its footholds,
G_k (P_k - S_k ΔF) <= h_k - margin: exact in single support (the stance sole moves rigidly); in
double support the hull moves with the reference's displacement, an approximation of the hull of
the moved soles used only in the preview, since both soles of an active double support have
landed and are locked; and each free foothold within kinematic reach of its stance sole
(FootstepConfig limits, in the stance-sole frame).
A footstep is free while its touch-down is more than `lock_time` ahead and it starts within the
horizon. The QP is built once and updated each step (H changes with S).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.footsteps.contact_schedule import ContactSchedule, Support
from walkman_locomotion.planning.footsteps.velocity import FootstepConfig, lateral_bounds
from walkman_locomotion.planning.lipm.model import Prediction, prediction_matrices
from walkman_locomotion.planning.lipm.mpc import LipmMpcConfig
from walkman_locomotion.planning.lipm.qp import (
    INACTIVE,
    HeightProfile,
    MpcPlan,
    build_plan,
    knot_gains,
    knot_phase_indices,
    make_dense_qp,
    solve,
)
from walkman_locomotion.planning.support_polygon import MAX_EDGES, rotation_2d
from walkman_msgs_py.records import LEFT, RIGHT


@dataclass(frozen=True)
class FootstepMpcConfig(LipmMpcConfig):
    """LipmMpcConfig plus the footstep terms of eq. (3.7)-(3.8)."""

    velocity_weight: float = 0.1  # β [1/(m/s)^2]
    footstep_weight: float = 10.0  # δ [1/m^2], pulls free footholds to the nominal plan
    max_free_steps: int = 2  # n_F
    lock_time: float = 0.15  # [s] a step within this of touch-down keeps its foothold

    def __post_init__(self) -> None:
        """Reject inconsistent values."""
        super().__post_init__()
        if self.footstep_weight <= 0.0 or self.max_free_steps < 1 or self.lock_time < 0.0:
            raise ConfigError(
                f"footstep_weight > 0, max_free_steps >= 1, lock_time >= 0 required, got {self}"
            )


def _phase_weights(
    schedule: ContactSchedule, free: list[int], n_cols: int
) -> tuple[np.ndarray, np.ndarray]:
    """Weights of the free footholds in each phase's ZMP reference at its start and end."""
    col = {j: c for c, j in enumerate(free)}
    n = len(schedule.phases)
    W0, W1 = np.zeros((n, n_cols)), np.zeros((n, n_cols))

    def onehot(step: int, weight: float = 1.0) -> np.ndarray:
        w = np.zeros(n_cols)
        if step in col:
            w[col[step]] = weight
        return w

    previous = np.zeros(n_cols)
    for i, phase in enumerate(schedule.phases):
        if phase.support == Support.DOUBLE:
            if phase.step_index >= 0:
                stance = 1 - schedule.steps[phase.step_index].side
                end = onehot(phase.foot_steps[stance])
            else:
                end = onehot(phase.foot_steps[LEFT], 0.5) + onehot(phase.foot_steps[RIGHT], 0.5)
            W0[i], W1[i] = previous, end
        else:
            stance = LEFT if phase.support == Support.LEFT else RIGHT
            end = onehot(phase.foot_steps[stance])
            W0[i] = W1[i] = end
        previous = end
    return W0, W1


def _knot_references(
    schedule: ContactSchedule, W0: np.ndarray, W1: np.ndarray, idx: np.ndarray, ts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """ZMP reference at the nominal footholds and its weights S_k on the free footholds.

    S_k interpolates the phase's start and end weights (W0, W1) linearly in time; a phase of
    infinite duration (the last) takes its end weights.

    Args:
        schedule: contact phases.
        W0: weights of the free footholds at each phase's start, (n_phases, n_F).
        W1: the same at each phase's end, (n_phases, n_F).
        idx: phase index per knot, (N,).
        ts: knot times [s], (N,).

    Returns:
        P_ref,k(F_nom) [m], (N, 2), and S_k, (N, n_F).
    """
    phases = [schedule.phases[i] for i in idx]
    dur = np.array([p.t_end - p.t_start for p in phases])
    s = np.where(
        np.isfinite(dur),
        np.clip(
            (ts - np.array([p.t_start for p in phases])) / np.where(dur > 0, dur, 1.0),
            0.0,
            1.0,
        ),
        1.0,
    )
    zref = np.stack([p.zmp_reference(tk) for p, tk in zip(phases, ts, strict=True)])
    return zref, (1.0 - s)[:, None] * W0[idx] + s[:, None] * W1[idx]


class FootstepMpc:
    """MPC of eq. (3.7)-(3.8); `step` returns the plan and the optimised footholds.

    Attributes:
        config: MPC parameters.
        footstep_config: reach limits of the free footholds.
    """

    config: FootstepMpcConfig
    footstep_config: FootstepConfig

    def __init__(self, config: FootstepMpcConfig, footstep_config: FootstepConfig) -> None:
        """Build the QP once: 2N + 2 n_F variables, 8N + 2 n_F inequalities."""
        N, nF = config.n_knots, config.max_free_steps
        qp = make_dense_qp(
            2 * N + 2 * nF,
            MAX_EDGES * N + 2 * nF,
            config.eps_abs,
            config.max_iter,
            config.initial_guess,
        )
        self.config = config
        self.footstep_config = footstep_config
        self._qp = qp
        self._initialized = False

    def free_steps(self, t: float, schedule: ContactSchedule) -> list[int]:
        """Indices of the footsteps optimised at t (touch-down beyond lock_time, in the horizon)."""
        cfg = self.config
        free = []
        for j in range(len(schedule.steps)):
            lift_off, touch_down = schedule.step_times(j)
            if touch_down > t + cfg.lock_time and schedule.phases[2 * j].t_start < t + cfg.horizon:
                free.append(j)
        return free[: cfg.max_free_steps]

    def step(
        self,
        state: np.ndarray,
        t: float,
        schedule: ContactSchedule,
        velocity_ref: np.ndarray | None = None,
        height_profile: HeightProfile | None = None,
        nominal: np.ndarray | None = None,
    ) -> MpcPlan:
        """Solve the horizon from `state` at t, optimising the free footholds.

        Args:
            state: CoM (3, 2) [[c], [ċ], [c̈]] at t, in the schedule's frame.
            t: time of knot 0 [s].
            schedule: contact phases; its footsteps are the nominal footholds.
            velocity_ref: Ċ_ref [m/s], (2,) or (N, 2).
            height_profile: predefined CoM height (eq. 3.9), None for constant.
            nominal: footholds the δ term pulls to [m], (n_steps, 2); default the schedule's.
                Pass the planned footholds when the schedule holds earlier optimised ones, else
                each re-plan pulls to the last optimum and the footholds drift (a ratchet).

        Returns:
            The plan; `footsteps` holds the optimised positions of `footstep_indices`.

        Raises:
            InfeasibleQP: the solver did not converge.
        """
        tic = time.perf_counter()
        cfg = self.config
        N, T, nF = cfg.n_knots, cfg.knot_period, cfg.max_free_steps
        t_knots = t + T * np.arange(0, N + 1)
        K_all = knot_gains(cfg.com_height, cfg.gravity, t_knots, height_profile)
        pred = prediction_matrices(T, N, K_all[1:])
        free = self.free_steps(t, schedule)
        W0, W1 = _phase_weights(schedule, free, nF)
        x0 = np.asarray(state, dtype=float)

        ts = t_knots[1:]
        zref, S = _knot_references(schedule, W0, W1, np.asarray(schedule.phase_index(ts)), ts)
        con_idx = knot_phase_indices(schedule, ts, T)
        _, S_c = _knot_references(schedule, W0, W1, con_idx, ts)
        vref = np.zeros((N, 2)) if velocity_ref is None else np.broadcast_to(velocity_ref, (N, 2))
        offset = np.zeros((nF, 2))  # schedule foothold - nominal foothold, for the δ term
        if nominal is not None and free:
            offset[: len(free)] = (
                np.array([schedule.steps[j].position[:2] for j in free]) - np.asarray(nominal)[free]
            )

        H, g = self._cost(pred, x0, float(np.sqrt(K_all[-1])), zref, S, vref, offset)
        C, lower, u = self._zmp_rows(schedule, con_idx, pred, x0, S_c)
        C_r, l_r, u_r = self._reach_rows(schedule, free, 2 * N + 2 * nF, N, nF)
        C[MAX_EDGES * N :], lower, u = C_r, np.r_[lower, l_r], np.r_[u, u_r]

        z, status, iterations = self._solve(H, g, C, lower, u)
        jerk = z[: 2 * N].reshape(2, N).T
        dF = z[2 * N :].reshape(2, nF).T[: len(free)]
        nominal = np.array([schedule.steps[j].position[:2] for j in free]).reshape(-1, 2)
        return build_plan(
            t_knots,
            x0,
            jerk,
            K_all,
            time.perf_counter() - tic,
            status,
            iterations,
            pred,
            footsteps=nominal + dF,
            footstep_indices=np.array(free, dtype=int),
        )

    def _cost(
        self,
        pred: Prediction,
        x0: np.ndarray,
        kinv: float,
        zref: np.ndarray,
        S: np.ndarray,
        vref: np.ndarray,
        offset: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Hessian and gradient of eq. (3.7) over z = [U_x; U_y; ΔF_x; ΔF_y].

        Per axis a, the cost is a sum of weighted residual blocks r = M z_a + e with
        z_a = [U_a; ΔF_a]: the ZMP tracking (γ_a), the velocity tracking (β) and the terminal
        capture point ξ_N = c_N + ċ_N sqrt(K_N) against the last ZMP reference (w_T), plus the
        jerk (α) and footstep (δ) regularisation on the diagonal.

        Args:
            pred: prediction matrices of the horizon.
            x0: initial CoM state (3, 2).
            kinv: sqrt(K_N) [s], the capture-point gain of the last knot.
            zref: ZMP reference at the nominal footholds [m], (N, 2).
            S: weights of the free footholds in the ZMP reference, (N, n_F).
            vref: Ċ_ref [m/s], (N, 2).
            offset: schedule foothold - nominal foothold [m], (n_F, 2).

        Returns:
            H (2N + 2 n_F, 2N + 2 n_F) and g (2N + 2 n_F,).
        """
        cfg = self.config
        N, nF = cfg.n_knots, cfg.max_free_steps
        Zu, Vu = pred.Zu, pred.Psi[:, 1, :]
        Xu = pred.Psi[-1, 0, :] + pred.Psi[-1, 1, :] * kinv
        n = 2 * N + 2 * nF
        H, g = np.zeros((n, n)), np.zeros(n)
        for a, gamma in enumerate((cfg.zmp_weight_x, cfg.zmp_weight_y)):
            ids = np.r_[a * N : (a + 1) * N, 2 * N + a * nF : 2 * N + (a + 1) * nF]
            blocks = [
                (gamma, np.hstack([Zu, -S]), pred.Zx @ x0[:, a] - zref[:, a]),
                (
                    cfg.velocity_weight,
                    np.hstack([Vu, np.zeros((N, nF))]),
                    pred.Phi[:, 1, :] @ x0[:, a] - vref[:, a],
                ),
                (
                    cfg.terminal_weight,
                    np.r_[Xu, -S[-1]][None, :],
                    np.atleast_1d(
                        (pred.Phi[-1, 0, :] + pred.Phi[-1, 1, :] * kinv) @ x0[:, a] - zref[-1, a]
                    ),
                ),
            ]
            Ha = np.diag(np.r_[np.full(N, cfg.jerk_weight), np.full(nF, cfg.footstep_weight)])
            ga = np.r_[np.zeros(N), cfg.footstep_weight * offset[:, a]]
            for w, M, e in blocks:
                Ha += w * M.T @ M
                ga += w * M.T @ e
            H[np.ix_(ids, ids)] = Ha
            g[ids] = ga
        return H, g

    def _zmp_rows(
        self,
        schedule: ContactSchedule,
        con_idx: np.ndarray,
        pred: Prediction,
        x0: np.ndarray,
        S_c: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """ZMP rows of eq. (3.8), G_k (P_k - S_k ΔF) <= h_k - margin, with room for the reach rows.

        Args:
            schedule: contact phases.
            con_idx: phase whose support polygon constrains each knot, (N,).
            pred: prediction matrices of the horizon.
            x0: initial CoM state (3, 2).
            S_c: weights of the free footholds in the constraining phase's reference, (N, n_F).

        Returns:
            C (8N + 2 n_F, 2N + 2 n_F) whose last 2 n_F rows are zero, and the lower and upper
            bounds of its first 8N rows, (8N,) each.
        """
        cfg = self.config
        N, nF = cfg.n_knots, cfg.max_free_steps
        Zu = pred.Zu
        Gk, hk = schedule.G[con_idx], schedule.h[con_idx]
        C = np.zeros((MAX_EDGES * N + 2 * nF, 2 * N + 2 * nF))
        for a in range(2):
            C[: MAX_EDGES * N, a * N : (a + 1) * N] = (Gk[:, :, a, None] * Zu[:, None, :]).reshape(
                -1, N
            )
            C[: MAX_EDGES * N, 2 * N + a * nF : 2 * N + (a + 1) * nF] = -(
                Gk[:, :, a, None] * S_c[:, None, :]
            ).reshape(-1, nF)
        free_zmp = np.stack([pred.Zx @ x0[:, 0], pred.Zx @ x0[:, 1]], axis=1)
        u = np.minimum(
            hk - cfg.zmp_margin - np.einsum("kij,kj->ki", Gk, free_zmp), INACTIVE
        ).ravel()
        lower = np.full(len(u), -INACTIVE)
        return C, lower, u

    def _solve(
        self, H: np.ndarray, g: np.ndarray, C: np.ndarray, lower: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, str, int]:
        """Initialise the QP on the first call, update it after; solve (warm-started)."""
        qp = self._qp
        if not self._initialized:
            qp.init(H, g, None, None, C, lower, u)
            self._initialized = True
        else:
            qp.update(H=H, g=g, C=C, l=lower, u=u)
        return solve(qp, H, g, C, lower, u)

    def _reach_rows(
        self, schedule: ContactSchedule, free: list[int], n: int, N: int, nF: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reach of each free foothold in its stance-sole frame (eq. 3.8), 2 rows per free step."""
        fc = self.footstep_config
        C = np.zeros((2 * nF, n))
        lower, upper = np.full(2 * nF, -INACTIVE), np.full(2 * nF, INACTIVE)
        col = {j: c for c, j in enumerate(free)}
        for c, j in enumerate(free):
            step = schedule.steps[j]
            single = schedule.phases[2 * j + 1]
            stance = 1 - step.side
            support = single.feet[stance]
            assert support is not None, "the stance sole of a single support is on the ground"
            Rt = rotation_2d(support.yaw).T
            rel = Rt @ (np.asarray(step.position[:2]) - support.xy)
            lo = np.array([-fc.max_step_backward, lateral_bounds(step.side, fc)[0]])
            hi = np.array([fc.max_step_forward, lateral_bounds(step.side, fc)[1]])
            rows = slice(2 * c, 2 * c + 2)
            for a in range(2):
                C[rows, 2 * N + a * nF + c] += Rt[:, a]
                origin = single.foot_steps[stance]
                if origin in col:
                    C[rows, 2 * N + a * nF + col[origin]] -= Rt[:, a]
            lower[rows], upper[rows] = np.minimum(lo, rel) - rel, np.maximum(hi, rel) - rel
        return C, lower, upper


__all__ = ["FootstepMpc", "FootstepMpcConfig"]
