"""The import direction of the architecture: algorithms never import rclpy (STYLE P1)."""

from __future__ import annotations

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
ALGORITHM_PACKAGES = ("walkman_locomotion", "walkman_description", "walkman_sim_bridge")
ADAPTER_PARTS = ("nodes", "orchestrator")


def _algorithm_modules() -> list[str]:
    mods = []
    for pkg in ALGORITHM_PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = rel.parts
            if (
                any(p in ADAPTER_PARTS for p in parts)
                or parts[-1] in ("node", "cli")
                or parts[-1].endswith("_node")
            ):
                continue
            mods.append(".".join(p for p in parts if p != "__init__"))
    return mods


def test_algorithm_modules_import_without_rclpy() -> None:
    modules = _algorithm_modules() + ["walkman_msgs_py.records", "walkman_msgs_py.errors"]
    code = "import sys\nsys.modules['rclpy'] = None\n" + "".join(f"import {m}\n" for m in modules)
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
