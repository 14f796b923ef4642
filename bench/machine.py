"""The machine line every benchmark prints (CPU, cores, load, Python and library versions)."""

from __future__ import annotations

import importlib
import os
import platform


def machine(*packages: str) -> str:
    """One paragraph: CPU model, logical CPUs, kernel, load average, the packages' versions."""
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    versions = ", ".join(
        f"{p} {getattr(importlib.import_module(p), '__version__', '?')}"
        for p in ("numpy", *packages)
    )
    return (
        f"machine: {cpu}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}, "
        f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}\n"
        f"python {platform.python_version()}, {versions}"
    )


def _fixed_workload(n: int) -> list[float]:
    """Wall times [us] of n runs of a fixed ~0.1 ms Python + numpy workload."""
    import time

    import numpy as np

    a, b = np.ones((30, 30)), np.ones(30)
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        for _ in range(100):
            a.dot(b)
        samples.append(time.perf_counter() - t0)
    return [x * 1e6 for x in samples]


def timing_noise(n: int = 3000) -> str:
    """Median / p99 of a fixed ~0.1 ms Python + numpy workload: the machine's own tail.

    A p99 several times the median here is the machine (a VM's preemption, interrupts), not the
    code under test: read the benchmarks' p99 against it.
    """
    import numpy as np

    us = np.asarray(_fixed_workload(n))
    median, p99 = float(np.median(us)), float(np.percentile(us, 99))
    return (
        f"timing noise: a fixed workload takes {median:.0f} / {p99:.0f} us median / p99 "
        f"(p99 = {p99 / median:.1f} x median)"
    )


def speed(n: int = 2000) -> float:
    """The fixed workload's median [us]: how fast the machine runs this code now (lower: faster).

    On a shared VM it moves with the host's other tenants, invisibly to the guest (no steal
    time): 2x within minutes was seen here. Print it beside wall-clock figures (a real-time
    factor) measured at different times.
    """
    import numpy as np

    return float(np.median(_fixed_workload(n)))


def stalls(seconds: float = 2.0, threshold: float = 50e-6) -> str:
    """How often and how long this thread stops although it never waits: the machine's pauses.

    A busy loop reads the clock; a gap over `threshold` is a pause of the (virtual) CPU. On a VM
    they are invisible to the guest (no steal time), and a computation of length L is hit by one
    with a probability of about L x rate: its p99 is then L plus a pause once that exceeds 1 %.
    """
    import time

    end = time.perf_counter() + seconds
    last, gaps = time.perf_counter(), []
    while last < end:
        now = time.perf_counter()
        if now - last > threshold:
            gaps.append(now - last)
        last = now
    if not gaps:
        return f"machine pauses: none over {threshold * 1e6:.0f} us in {seconds:.0f} s"
    gaps.sort()
    rate = len(gaps) / seconds
    return (
        f"machine pauses: {rate:.0f} /s over {threshold * 1e6:.0f} us (a busy thread, "
        f"{seconds:.0f} s), median {gaps[len(gaps) // 2] * 1e6:.0f} us, "
        f"p90 {gaps[int(0.9 * len(gaps))] * 1e6:.0f} us: a 100 us tick is hit "
        f"{100 * rate * 100e-6:.1f} % of the time"
    )
