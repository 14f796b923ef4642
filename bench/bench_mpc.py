"""Benchmark the LIPM MPC (thesis eq. 3.4-3.5): our proxsuite QP against the same problem in qpmpc.

Records the MPC problems of two closed-loop walks of a LIPM plant at 0.3 m/s driven by the
walking pattern generator (event-triggered re-planning, predefined footsteps): a nominal walk,
and one pushed sideways three times (0.2 m/s impulses, §3.3.3) so that the ZMP constraints bind.
Then replays every problem, in order, through
  - ours: `LipmMpc.step` (proxsuite dense QP built once, updated, warm-started), production
    config and the same config without the capture-point terminal term (qpmpc cannot express it);
  - qpmpc 3.3.0: `solve_mpc(problem, "proxqp")` (rebuilt each call), and its `MPCQP` built once
    with the cost vector updated and the constraints reassigned, solved by qpsolvers (proxqp, daqp).
qpmpc pitfalls handled (see solver_notes): its stage cost skips the last state, so a terminal
cost of the same weight previews the last ZMP; `update_constraint_vector` keeps the footholds the
QP was built with, so G and h are reassigned for every new footstep (here: every call). Its
constraints also skip the last state, so its problem lacks our constraint on the last knot's ZMP:
that alone explains the solution gap printed under pushes (without that row both agree to 0.1 mm).
Times include the per-call data preparation (references, polygons). Printed, not asserted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from machine import machine as _machine  # noqa: E402


def machine() -> str:
    """The machine line (bench/machine.py)."""
    return _machine("proxsuite", "qpsolvers", "qpmpc")


def record(pushes: list[tuple[float, np.ndarray]], duration: float) -> list[tuple]:
    """Closed-loop walk; returns the (state, t, schedule) of every MPC call."""
    from walkman_locomotion.planning import FootPose, WalkingPatternConfig, WalkingPatternGenerator
    from walkman_locomotion.planning.lipm.model import GRAVITY, integrate_lipm
    from walkman_locomotion.planning.support_polygon import halfplanes, polygon_violation

    cfg = WalkingPatternConfig()
    h = cfg.mpc.com_height
    omega = np.sqrt(GRAVITY / h)
    wpg = WalkingPatternGenerator(
        cfg, 0.0, FootPose(np.array([0.0, 0.175, 0.0])), FootPose(np.array([0.0, -0.175, 0.0]))
    )
    problems: list[tuple] = []
    mpc = wpg._replanner.mpc
    solve = mpc.step

    def spy(state, t, schedule, **kw):
        problems.append((np.array(state), t, schedule))
        return solve(state, t, schedule, **kw)

    mpc.step = spy
    c, v, a, dt = np.zeros(2), np.zeros(2), np.zeros(2), 0.01
    for k in range(int(round(duration / dt))):
        t = k * dt
        if k == 50:
            wpg.set_velocity_command(0.3, 0.0, 0.0, t)
        for t_push, dv in pushes:
            if k == int(round(t_push / dt)):
                v = v + dv
        state = np.zeros((3, 3))
        state[:, :2] = np.stack([c, v, a])
        target = wpg.step(state, t)
        # stand-in for the whole-body controller: capture-point feedback, ZMP clipped to the soles
        p = target.zmp[:2] + 2.0 * (
            c + v / omega - target.com_position[:2] - target.com_velocity[:2] / omega
        )
        G, hh = halfplanes(wpg.schedule.support_polygon(t, margin=0.0))
        s = 1.0
        while polygon_violation(target.zmp[:2] + s * (p - target.zmp[:2]), G, hh) > 0.0 and s > 0.0:
            s -= 0.02
        p = target.zmp[:2] + max(s, 0.0) * (p - target.zmp[:2])
        a = omega**2 * (c - p)
        c, v = integrate_lipm(c, v, p, omega, dt)
    return problems


class QpmpcLipm:
    """Our LIPM problem in qpmpc terms, per axis s = [sqrt(γ) p, ε ċ, ε c̈] so that qpmpc's uniform
    state cost is γ (p - p_ref)^2 (+ ε^2 regularisation), stacked x then y: 6 states, 2 jerks."""

    def __init__(self, cfg, eps: float = 1e-3) -> None:
        from qpmpc import MPCProblem

        from walkman_locomotion.planning.lipm.model import jerk_transition

        T, K = cfg.knot_period, cfg.com_height / cfg.gravity
        A, B = jerk_transition(T)
        blocks_A, blocks_B, scale = [], [], []
        for gamma in (cfg.zmp_weight_x, cfg.zmp_weight_y):
            M = np.array(
                [[np.sqrt(gamma), 0.0, -np.sqrt(gamma) * K], [0.0, eps, 0.0], [0.0, 0.0, eps]]
            )
            blocks_A.append(M @ A @ np.linalg.inv(M))
            blocks_B.append(M @ B)
            scale.append(M)
        Ab, Bb = np.zeros((6, 6)), np.zeros((6, 2))
        for a in range(2):
            Ab[3 * a : 3 * a + 3, 3 * a : 3 * a + 3] = blocks_A[a]
            Bb[3 * a : 3 * a + 3, a] = blocks_B[a]
        self.cfg, self.M, self.N = cfg, scale, cfg.n_knots
        self.sqrt_gamma = np.sqrt([cfg.zmp_weight_x, cfg.zmp_weight_y])
        self.problem = MPCProblem(
            transition_state_matrix=Ab,
            transition_input_matrix=Bb,
            ineq_state_matrix=[np.zeros((8, 6))] * self.N,
            ineq_input_matrix=None,
            ineq_vector=[np.full(8, 1e6)] * self.N,
            nb_timesteps=self.N,
            terminal_cost_weight=1.0,  # pitfall 1: the last ZMP sample, with the same weight
            stage_state_cost_weight=1.0,
            stage_input_cost_weight=cfg.jerk_weight,
            initial_state=np.zeros(6),
            goal_state=np.zeros(6),
            target_states=np.zeros(6 * self.N),
        )
        self.mpc_qp = None

    def update(self, state: np.ndarray, t: float, schedule) -> None:
        """Initial state, targets and (pitfall 2) the constraints of the knots' footholds."""
        from walkman_locomotion.planning.lipm.qp import knot_polygons

        cfg, N = self.cfg, self.N
        T = cfg.knot_period
        s0 = np.r_[self.M[0] @ state[:, 0], self.M[1] @ state[:, 1]]
        ts = t + T * np.arange(0, N + 1)
        zref = schedule.zmp_references(ts)
        targets = np.zeros((N + 1, 6))
        targets[:, 0], targets[:, 3] = (
            self.sqrt_gamma[0] * zref[:, 0],
            self.sqrt_gamma[1] * zref[:, 1],
        )
        G, h = knot_polygons(schedule, ts[1:N], T)  # qpmpc constrains states 0..N-1
        C = [np.zeros((8, 6))]
        e = [np.full(8, 1e6)]
        for k in range(N - 1):
            Ck = np.zeros((8, 6))
            Ck[:, 0], Ck[:, 3] = G[k, :, 0] / self.sqrt_gamma[0], G[k, :, 1] / self.sqrt_gamma[1]
            C.append(Ck)
            e.append(np.minimum(h[k] - cfg.zmp_margin, 1e6))
        p = self.problem
        p.update_initial_state(s0)
        p.update_target_states(targets[:N].ravel())
        p.update_goal_state(targets[N])
        p.ineq_state_matrix, p.ineq_vector = C, e

    def solve_rebuilt(self) -> np.ndarray:
        """qpmpc.solve_mpc: the QP is built from the problem at every call."""
        from qpmpc import solve_mpc

        return solve_mpc(self.problem, "proxqp").inputs

    def solve_reused(self, solver: str) -> np.ndarray:
        """MPCQP built once; cost vector updated, G and h reassigned, solved through qpsolvers."""
        import qpsolvers
        from qpmpc import MPCQP
        from scipy.linalg import block_diag

        if self.mpc_qp is None:
            self.mpc_qp = MPCQP(self.problem)
        qp, p = self.mpc_qp, self.problem
        qp.update_cost_vector(p)
        Cb = block_diag(*p.ineq_state_matrix)
        qp.G = Cb @ qp.Psi
        qp.h = np.hstack(p.ineq_vector) - Cb @ qp.Phi @ p.initial_state
        return qpsolvers.solve_problem(qp.problem, solver=solver).x.reshape(self.N, 2)


def stats(samples: list[float]) -> tuple[float, float]:
    """(median, p99) in microseconds."""
    a = np.asarray(samples) * 1e6
    return float(np.median(a)), float(np.percentile(a, 99))


class Clock:
    """Wall and thread-CPU time of a block, appended to two lists."""

    def __init__(self, wall: list[float], cpu: list[float]) -> None:
        self.wall, self.cpu = wall, cpu

    def __enter__(self) -> Clock:
        self._w, self._c = time.perf_counter(), time.thread_time()
        return self

    def __exit__(self, *exc: object) -> None:
        self.wall.append(time.perf_counter() - self._w)
        self.cpu.append(time.thread_time() - self._c)


VARIANTS = [
    ("ours", "ours: LipmMpc.step, production (warm start, capture-point term)"),
    ("same", "ours: LipmMpc.step, same problem as qpmpc (warm start)"),
    ("same_qp", "ours:   of which proxsuite update + solve"),
    ("same_eq", "ours: same problem, initial guess 'equality_constrained'"),
    ("rebuilt", "qpmpc: solve_mpc(problem, 'proxqp'), QP rebuilt each call"),
    ("reused_proxqp", "qpmpc: MPCQP reused, G/h reassigned, qpsolvers proxqp"),
    ("reused_daqp", "qpmpc: MPCQP reused, G/h reassigned, qpsolvers daqp"),
]


def bench(name: str, problems: list[tuple], repeat: int) -> None:
    """Replay `problems` `repeat` times through every variant and print a table."""
    from walkman_locomotion.planning import LipmMpc, LipmMpcConfig

    production = LipmMpcConfig()
    same = replace(production, terminal_weight=0.0)
    wall: dict[str, list[float]] = {k: [] for k, _ in VARIANTS}
    cpu: dict[str, list[float]] = {k: [] for k, _ in VARIANTS}
    ours, ours_same = LipmMpc(production), LipmMpc(same)
    ours_eq = LipmMpc(replace(same, initial_guess="equality_constrained"))
    original = ours_same._solve

    def timed_solve(*args):
        with Clock(wall["same_qp"], cpu["same_qp"]):
            return original(*args)

    ours_same._solve = timed_solve
    q = QpmpcLipm(same)
    diff_first, diff_zmp, active = 0.0, 0.0, 0
    total = repeat * len(problems)
    for r in range(repeat):
        for i, (state, t, schedule) in enumerate(problems):
            with Clock(wall["ours"], cpu["ours"]):
                ours.step(state, t, schedule)
            with Clock(wall["same"], cpu["same"]):
                plan = ours_same.step(state, t, schedule)
            active += int(np.any(ours_same._qp.results.z > 1e-8))
            with Clock(wall["same_eq"], cpu["same_eq"]):
                ours_eq.step(state, t, schedule)
            with Clock(wall["rebuilt"], cpu["rebuilt"]):
                q.update(state, t, schedule)
                U = q.solve_rebuilt()
            for solver in ("proxqp", "daqp"):
                with Clock(wall[f"reused_{solver}"], cpu[f"reused_{solver}"]):
                    q.update(state, t, schedule)
                    q.solve_reused(solver)
            if r == 0:  # same problem: the applied jerk and the ZMP on knots 1..N-1 agree
                from walkman_locomotion.planning.lipm.model import knot_states

                X = knot_states(state, U, plan.period)
                zmp = X[:, 0] - plan.zmp_gain[:, None] * X[:, 2]
                diff_first = max(diff_first, float(np.max(np.abs(U[0] - plan.jerk[0]))))
                diff_zmp = max(diff_zmp, float(np.max(np.abs(zmp[1:-1] - plan.zmp[1:-1]))))
            done = r * len(problems) + i + 1
            if done % 200 == 0:
                print(f"  {name}: {done}/{total} solves", file=sys.stderr, flush=True)
    base_w, base_c = stats(wall["same"]), stats(cpu["same"])
    print(
        f"\n{name}: {len(problems)} MPC problems x {repeat}; ZMP constraints active in "
        f"{100.0 * active / total:.0f} % of the solves"
    )
    print(f"  {'':62s} {'wall [us]':>17s}  {'thread CPU [us]':>17s}  {'CPU ratio':>11s}")
    print(
        f"  {'variant':62s} {'median':>8s} {'p99':>8s}  {'median':>8s} {'p99':>8s}"
        f"  {'med':>5s} {'p99':>5s}"
    )
    for key, label in VARIANTS:
        (mw, pw), (mc, pc) = stats(wall[key]), stats(cpu[key])
        print(
            f"  {label:62s} {mw:8.1f} {pw:8.1f}  {mc:8.1f} {pc:8.1f}"
            f"  {mc / base_c[0]:5.2f} {pc / base_c[1]:5.2f}"
        )
    print(
        f"  ours vs qpmpc on the same problem: first jerk differs by at most "
        f"{diff_first:.1e} m/s^3, "
        f"ZMP on knots 1..N-1 by {diff_zmp * 1e3:.2f} mm (qpmpc does not constrain knot N)"
    )
    del base_w


def main(argv: list[str] | None = None) -> int:
    """Parse arguments, record the walks, replay them, print the tables."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--duration", type=float, default=10.0, help="walk duration [s] (default 10)"
    )
    parser.add_argument("--repeat", type=int, default=10, help="replays of each walk (default 10)")
    args = parser.parse_args(argv)
    try:
        print(machine())
        print("recording the walks ...", file=sys.stderr, flush=True)
        nominal = record([], args.duration)
        pushed = record(
            [
                (3.0, np.array([0.0, 0.2])),
                (5.0, np.array([0.0, -0.2])),
                (7.0, np.array([0.0, 0.2])),
            ],
            args.duration,
        )
        bench("nominal walk", nominal, args.repeat)
        bench("three lateral pushes", pushed, args.repeat)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
