"""The lines the benchmarks read (TICKSTATS, RECORDERSTATS) and the optional profile."""

from __future__ import annotations

import contextlib
import os
import resource
import time
from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from walkman_locomotion.recording.recorder import McapRecorder


class TickStats:
    """Per-tick compute time; `line()` is the parsable TICKSTATS line the benchmarks read.

    Also the process CPU time from the first tick on (all threads: executor, DDS, callbacks),
    unless `process_cpu` is False (a node sharing its process: the host's line has it).

    Attributes:
        node_name: the name in the line.  process_cpu: the line has the process CPU per tick.
    """

    def __init__(self, node_name: str, process_cpu: bool = True) -> None:
        """No tick yet."""
        self.node_name = node_name
        self.process_cpu = process_cpu
        self._samples: list[float] = []
        self._t0 = 0.0
        self._cpu0: float | None = None

    def start(self) -> None:
        """Mark the beginning of a tick."""
        self._t0 = time.perf_counter()
        if self._cpu0 is None:
            self._cpu0 = time.process_time()

    def stop(self) -> None:
        """Mark the end of a tick."""
        self._samples.append(time.perf_counter() - self._t0)

    def line(self) -> str:
        """'TICKSTATS node=<name> median_us=<x> p99_us=<y> n=<n> cpu_us_per_tick=<z>'."""
        if not self._samples:
            return f"TICKSTATS node={self.node_name} median_us=nan p99_us=nan n=0"
        s = np.array(self._samples) * 1e6
        line = (
            f"TICKSTATS node={self.node_name} median_us={np.median(s):.1f} "
            f"p99_us={np.percentile(s, 99):.1f} n={len(s)}"
        )
        if not self.process_cpu:
            return line
        cpu = (time.process_time() - (self._cpu0 or 0.0)) * 1e6 / len(s)
        return f"{line} cpu_us_per_tick={cpu:.1f}"


def recorder_stats_line(recorder: McapRecorder) -> str:
    """The recorder's RECORDERSTATS line (bench/bench_stand.py parses it), once it is closed.

    'RECORDERSTATS messages=<n> cpu_s=<x> run_cpu_s=<y> writer_cpu_s=<z> journaled=<m>': the
    messages appended, the process CPU time [s] (user + system), that from the first /clock on,
    the writer thread's, and the messages merged from the journals.
    """
    usage = resource.getrusage(resource.RUSAGE_SELF)
    cpu = usage.ru_utime + usage.ru_stime
    return (
        f"RECORDERSTATS messages={recorder.received} cpu_s={cpu:.3f} "
        f"run_cpu_s={cpu - (recorder.cpu_at_first or cpu):.3f} "
        f"writer_cpu_s={recorder.writer_cpu:.3f} "
        f"journaled={recorder.journaled}"
    )


@contextlib.contextmanager
def profiled(name: str) -> Iterator[None]:
    """CProfile the block into `$WALKMAN_PROFILE/<name>.prof` when that variable names a folder.

    The main thread only (the executor's callbacks run there); `python -m pstats FILE` reads it.
    """
    folder = os.environ.get("WALKMAN_PROFILE")
    if not folder:
        yield
        return
    import cProfile

    profile = cProfile.Profile()
    profile.enable()
    try:
        yield
    finally:
        profile.disable()
        os.makedirs(folder, exist_ok=True)
        profile.dump_stats(os.path.join(folder, f"{name}.prof"))
