"""Benchmark the whole-body controller tick (state in -> command out, in-process, no DDS).

Runs WALK-MAN in MuJoCo under the whole-body controller (thesis §5.3) swaying its CoM 5 cm
sideways at 0.5 Hz, times every `WholeBodyController.step` (wall clock and thread CPU time) and
splits it into dynamics (estimator + Pinocchio), QP assembly and proxsuite update + solve, for the
compiled kernel (`wbc.native`, the default: control/native/) and for the Python QP it stands in
for. Then it replays the recorded QPs through proxsuite (built once, warm-started, as in the
controller) and through a second solver from PyPI (daqp via qpsolvers, cold) and prints the ratio.
The simulator's own time is excluded. Figures are printed, not asserted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from machine import machine as _machine  # noqa: E402
from machine import stalls, timing_noise  # noqa: E402


def machine() -> str:
    """The machine line (bench/machine.py)."""
    return _machine("pinocchio", "proxsuite")


def stats(samples: list[float]) -> str:
    """'median / p99 [us]' of samples in seconds."""
    a = np.asarray(samples) * 1e6
    return f"{np.median(a):7.1f} / {np.percentile(a, 99):7.1f}"


def run_variant(
    variant: str, duration: float, warmup: float, repeat: int = 3, native: bool = True
) -> list[dict[str, np.ndarray]]:
    """Closed-loop sway; prints the tick timings and returns the QPs of the timed ticks.

    The dynamics part is the estimator, the targets and Pinocchio's `computeAllTerms` (the
    kernel times its Pinocchio call apart); assembly fills the QP's matrices (tasks, dynamics and
    contact rows); solve is proxsuite's update + warm-started solve; the rest is the App. A
    command. Pinocchio + assembly + solve is what TSID's `computeProblemData` + `solve` do
    (TSID 1.10: 60 us median on this machine, timed in a loop of those two calls). In the
    closed loop the simulator runs between ticks and leaves the caches cold; the replay runs the
    recorded ticks back to back, as TSID's loop did. The diagnostics and the estimate (`report`,
    made after the command is out) are timed apart.
    """
    from walkman_locomotion.control.wbc.config import WbcConfig
    from walkman_locomotion.control.wbc.controller import WholeBodyController
    from walkman_msgs_py.records import LocomotionReferenceRecord
    from walkman_sim_bridge.config import SimConfig
    from walkman_sim_bridge.simulator import MujocoSimulator

    sim = MujocoSimulator(SimConfig(variant=variant))
    config = WbcConfig(variant=variant, native=native)
    wbc = WholeBodyController(config)
    kind = type(wbc.qp).__name__  # NativeWbcQP, or WbcQP (asked for, or no kernel built)
    readings = sim.reset()
    log: list[tuple[object, object]] = []  # (readings, reference) of every tick, for the replay
    for _ in range(int(round(wbc.config.stance_transition * 1000)) + 200):  # settle on the stance
        log.append((readings, None))
        command, _, _ = wbc.step(readings, None)
        readings = sim.step(command)
    n_settle = len(log)
    assert wbc.stance is not None
    stance = wbc.stance.targets
    omega, amplitude, t0 = 2 * np.pi * 0.5, 0.05, readings.t
    wall: list[float] = []
    cpu: list[float] = []
    report: list[float] = []  # diagnostics + estimate, after the command (off its critical path)
    parts: dict[str, list[float]] = {
        "estimator + targets": [],
        "Pinocchio": [],
        "assembly": [],
        "solve": [],
    }
    problems: list[dict[str, np.ndarray]] = []
    failures = 0
    n_ticks = int(round((warmup + duration) * 1000))
    for k in range(n_ticks):
        t = readings.t - t0
        ramp = min(t / 1.0, 1.0)  # amplitude ramped in over 1 s (no velocity step)
        e = np.array([0.0, 1.0, 0.0])
        y, vy = amplitude * ramp * np.sin(omega * t), amplitude * ramp * omega * np.cos(omega * t)
        reference = LocomotionReferenceRecord(
            readings.t,
            stance.p_com + y * e,
            vy * e,
            -(omega**2) * y * e,
            stance.p_zmp,
            np.array([0.0, 0.0, 0.0, 1.0]),
            stance.feet,
            (True, True),
        )
        log.append((readings, reference))
        c0, w0 = time.thread_time(), time.perf_counter()
        command = wbc.command(readings, reference)
        w1, c1 = time.perf_counter(), time.thread_time()
        diagnostics, _ = wbc.report()
        w2 = time.perf_counter()
        if k >= warmup * 1000:
            wall.append(w1 - w0)
            cpu.append(c1 - c0)
            report.append(w2 - w1)
            pinocchio = wbc.last_solution.dynamics_time  # the kernel's; 0: in the Python part
            parts["estimator + targets"].append(diagnostics.dynamics_time - pinocchio)
            parts["Pinocchio"].append(pinocchio)
            parts["assembly"].append(diagnostics.assembly_time)
            parts["solve"].append(diagnostics.solve_time)
            problems.append({key: value.copy() for key, value in wbc.qp.problem.items()})
            failures += diagnostics.status not in (0, 2)
        readings = sim.step(command)
    nv, n_eq, n_in = wbc.robot.nv, wbc.qp.n_eq, wbc.qp.n_in
    print(
        f"\n{variant}, {kind}: nv={nv}, QP {wbc.qp.n_x} variables, {n_eq} equalities, "
        f"{n_in} inequalities; {len(wall)} ticks, {failures} failed"
    )
    rest = np.asarray(wall) - sum(np.asarray(samples) for samples in parts.values())
    print(f"  tick, state in -> command out (wall)  median / p99 [us]: {stats(wall)}")
    print(f"  tick (thread CPU time)                median / p99 [us]: {stats(cpu)}")
    for name, samples in parts.items():
        if name == "Pinocchio" and not any(samples):
            print(f"    {name:<35} (in the line above: the Python QP updates its model there)")
            continue
        print(f"    {name:<35} median / p99 [us]: {stats(samples)}")
    print(f"    {'App. A command':<35} median / p99 [us]: {stats(list(rest))}")
    if any(parts["Pinocchio"]):  # the compiled part, what TSID's computeProblemData + solve does
        kernel = sum(np.asarray(parts[k]) for k in ("Pinocchio", "assembly", "solve"))
        print(
            f"  Pinocchio + assembly + solve (TSID's 60 us)  median / p99 [us]: "
            f"{stats(list(kernel))}"
        )
    print(f"  then diagnostics + estimate (report)  median / p99 [us]: {stats(report)}")
    # the same ticks again, back to back (no simulator in between: warm caches), `repeat` times:
    # the other processes of a loaded machine inflate some runs, the best one is the code's figure
    best: list[float] | None = None
    best_kernel: list[float] = []
    for _ in range(repeat):
        replay = WholeBodyController(config)
        hot: list[float] = []
        hot_kernel: list[float] = []  # Pinocchio + assembly + solve, in the compiled kernel
        for k, (r, ref) in enumerate(log):
            c0 = time.thread_time()
            replay.command(r, ref)  # type: ignore[arg-type]
            if k >= n_settle + warmup * 1000:
                hot.append(time.thread_time() - c0)
                solution = replay.last_solution
                hot_kernel.append(
                    solution.dynamics_time + solution.assembly_time + solution.solve_time
                )
            replay.report()
        if best is None or np.median(hot) < np.median(best):
            best, best_kernel = hot, hot_kernel
    assert best is not None
    print(
        f"  tick replayed back to back (thread CPU, best of {repeat}) median / p99 [us]: "
        f"{stats(best)}"
    )
    if any(parts["Pinocchio"]):  # TSID's 60 us came from such a loop (no simulator in between)
        print(
            f"    of which Pinocchio + assembly + solve         median / p99 [us]: "
            f"{stats(best_kernel)}"
        )
    return problems


def compare_solvers(problems: list[dict[str, np.ndarray]]) -> None:
    """proxsuite (built once, warm start) vs daqp (qpsolvers, cold) on the same problems."""
    import proxsuite

    p0 = problems[0]
    n, n_eq, n_in = p0["H"].shape[0], p0["A"].shape[0], p0["C"].shape[0]
    qp = proxsuite.proxqp.dense.QP(n, n_eq, n_in)
    qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
    qp.settings.eps_abs, qp.settings.eps_rel, qp.settings.verbose = 1e-6, 0.0, False
    qp.init(p0["H"], p0["g"], p0["A"], p0["b"], p0["C"], p0["l"], p0["u"])
    qp.solve()
    t_prox, x_prox = [], []
    for p in problems:
        t = time.perf_counter()
        qp.update(p["H"], p["g"], p["A"], p["b"], p["C"], p["l"], p["u"])
        qp.solve()
        t_prox.append(time.perf_counter() - t)
        x_prox.append(qp.results.x.copy())
    print(f"  proxsuite dense, update + warm solve  median / p99 [us]: {stats(t_prox)}")
    try:
        import qpsolvers
    except ImportError:
        print("  qpsolvers not installed: no second solver")
        return
    for solver in ("daqp", "quadprog"):
        if solver not in qpsolvers.available_solvers:
            print(f"  {solver}: not installed")
            continue
        t_other, gap = [], []
        for p, x_ref in zip(problems, x_prox, strict=True):
            finite = p["u"] < 1e19
            lower = p["l"] > -1e19
            G = np.vstack((p["C"][finite], -p["C"][lower]))  # noqa: N806
            h = np.concatenate((p["u"][finite], -p["l"][lower]))
            t = time.perf_counter()
            x = qpsolvers.solve_qp(p["H"], p["g"], G, h, p["A"], p["b"], solver=solver)
            t_other.append(time.perf_counter() - t)
            gap.append(
                np.inf
                if x is None
                else abs(cost(p, x) - cost(p, x_ref)) / max(1.0, abs(cost(p, x)))
            )
        ratio = np.median(t_other) / np.median(t_prox)
        print(
            f"  {solver} via qpsolvers, cold           median / p99 [us]: {stats(t_other)}  "
            f"(median time {ratio:.2f}x proxsuite's; max relative cost gap {np.max(gap):.1e})"
        )


def cost(p: dict[str, np.ndarray], x: np.ndarray) -> float:
    """The QP objective 1/2 x^T H x + g^T x."""
    return float(0.5 * x @ p["H"] @ x + p["g"] @ x)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--variant", choices=("lower_body", "full_body", "both"), default="both")
    parser.add_argument(
        "--duration", type=float, default=4.0, help="timed sim seconds per variant [s]"
    )
    parser.add_argument("--warmup", type=float, default=0.5, help="untimed sim seconds before [s]")
    parser.add_argument("--repeat", type=int, default=3, help="replays of the recorded ticks")
    parser.add_argument("--no-solvers", action="store_true", help="skip the solver comparison")
    parser.add_argument(
        "--implementation",
        choices=("native", "python", "both"),
        default="both",
        help="the compiled kernel, the Python QP, or both one after the other",
    )
    args = parser.parse_args(argv)
    print(machine())
    print(timing_noise())
    print(stalls())
    variants = ("lower_body", "full_body") if args.variant == "both" else (args.variant,)
    try:
        kinds = (
            (True, False) if args.implementation == "both" else (args.implementation == "native",)
        )
        for variant in variants:
            for native in kinds:
                problems = run_variant(variant, args.duration, args.warmup, args.repeat, native)
            if not args.no_solvers:
                compare_solvers(problems)
    except KeyboardInterrupt:
        return 130
    load = os.getloadavg()
    print(f"\nload average at the end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
