"""Per-query time of the chapter-4 forward-model planners (thesis: < 0.5 ms per query in C++).

Times `ForwardModelPlanner.plan` (one rollout of the current step + Algorithm 1's secant
iterations over the next step) for the sagittal four-link and the lateral two-link models of
WALK-MAN, from random states around a nominal gait, each alone and both planes of one state back
to back (one replanner query); with the compiled query (`SearchConfig.native`, codegen.py) and
with casadi's virtual machine (the reference); optionally the multiple-shooting NLP (ipopt).
Prints the machine first; wall and process-CPU times (a busy machine inflates wall time, CPU time
less so).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from machine import machine as _machine  # noqa: E402

from walkman_locomotion.planning.forward_model.touchdown_correction import (
    LATERAL_SEARCH,
    MULTIPLE_SHOOTING,
    ForwardModelPlanner,
    LateralModel,
    SagittalModel,
    SearchConfig,
    lipm_lateral_rate,
    lipm_sagittal_rate,
)


def machine() -> str:
    """The machine line (bench/machine.py)."""
    return _machine("casadi")


def bench(name: str, query: Callable[[int], object], n: int) -> None:
    query(0)  # first call allocates casadi work memory
    wall, cpu, iterations = [], [], []
    for i in range(n):
        w0, c0 = time.perf_counter(), time.process_time()
        plan = query(i)
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
        plans = plan if isinstance(plan, tuple) else (plan,)
        iterations.append(sum(getattr(p, "iterations", 0) for p in plans))
    w, c = np.array(wall) * 1e3, np.array(cpu) * 1e3
    print(
        f"{name:<36} n={n:<5d} wall median {np.median(w):7.3f} ms  "
        f"p99 {np.percentile(w, 99):7.3f} ms"
        f" | cpu median {np.median(c):7.3f} ms  p99 {np.percentile(c, 99):7.3f} ms"
        f" | iterations mean {np.mean(iterations):.2f}"
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", "--queries", type=int, default=500, help="queries per planner")
    parser.add_argument(
        "--shooting", type=int, default=20, help="queries of the multiple-shooting NLP (0: skip)"
    )
    args = parser.parse_args(argv)
    print(machine())
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    sagittal_model, lateral_model = SagittalModel(), LateralModel()
    print(f"build: both models {time.perf_counter() - t0:.2f} s")
    t0 = time.perf_counter()
    sagittal = ForwardModelPlanner(SearchConfig(), sagittal_model)
    lateral = ForwardModelPlanner(LATERAL_SEARCH, lateral_model)
    built = [planner.native.path.name for planner in (sagittal, lateral) if planner.native]
    print(
        f"build: compiled queries {time.perf_counter() - t0:.2f} s ({', '.join(built) or 'none'})"
    )
    sagittal_vm = ForwardModelPlanner(replace(SearchConfig(), native=False), sagittal_model)
    lateral_vm = ForwardModelPlanner(replace(LATERAL_SEARCH, native=False), lateral_model)
    des_s, des_l = lipm_sagittal_rate(0.3, 0.4, 0.866), lipm_lateral_rate(0.362, 0.4, 0.9)
    n = max(args.queries, 1)
    x_sag = np.array([-0.17, 0.866, 0.0, 0.17, 0.95, 0.0, 0.0, -0.5]) + rng.normal(
        0.0, [0.03, 0.005, 0.02, 0.03, 0.2, 0.02, 0.1, 0.3], (n, 8)
    )
    x_lat = np.array([0.0, 0.3]) + rng.normal(0.0, [0.03, 0.2], (n, 2))
    t_rem = rng.uniform(0.1, 0.4, n)

    for label, sag_planner, lat_planner in (
        ("compiled", sagittal, lateral),
        ("casadi VM", sagittal_vm, lateral_vm),
    ):

        def sag(i: int, planner: ForwardModelPlanner = sag_planner) -> object:
            return planner.plan(x_sag[i], -0.17, 0.0, t_rem[i], 0.4, des_s)

        def lat(i: int, planner: ForwardModelPlanner = lat_planner) -> object:
            return planner.plan(x_lat[i], -1.0, 0.0, t_rem[i], 0.4, des_l)

        def both(i: int) -> object:
            return sag(i), lat(i)  # iterations: both planes'

        bench(f"sagittal 4-link, secant, {label}", sag, n)
        bench(f"lateral 2-link, secant, {label}", lat, n)
        bench(f"both planes, secant, {label}", both, n)
    if args.shooting > 0:
        t0 = time.perf_counter()
        shooting = MULTIPLE_SHOOTING
        sag_ms = ForwardModelPlanner(replace(SearchConfig(), method=shooting), sagittal_model)
        lat_ms = ForwardModelPlanner(replace(LATERAL_SEARCH, method=shooting), lateral_model)
        print(f"build: both shooting NLPs {time.perf_counter() - t0:.2f} s (ipopt)")
        m = args.shooting
        bench(
            "sagittal, multiple shooting",
            lambda i: sag_ms.plan(x_sag[i], -0.17, 0.0, t_rem[i], 0.4, des_s),
            m,
        )
        bench(
            "lateral, multiple shooting",
            lambda i: lat_ms.plan(x_lat[i], -1.0, 0.0, t_rem[i], 0.4, des_l),
            m,
        )


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:
        sys.exit(130)
