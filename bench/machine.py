"""The machine line every benchmark prints (CPU, cores, load, Python and library versions)."""

from __future__ import annotations

import importlib
import os
import platform


def machine(*packages: str) -> str:
    """One paragraph: CPU model, logical CPUs, kernel, load average, and the given packages' versions."""
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    versions = ", ".join(f"{p} {getattr(importlib.import_module(p), '__version__', '?')}"
                         for p in ("numpy", *packages))
    return (f"machine: {cpu}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}, "
            f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}\n"
            f"python {platform.python_version()}, {versions}")
