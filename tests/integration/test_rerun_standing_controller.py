"""`walkman rerun` on a real node, as the README shows it: the standing controller, `--set kp=...`.

A short real recording (scenarios/stand.yaml cut to 1 s, run by the orchestrator: bridge, standing
controller, recorder over DDS), then `walkman rerun RUN/run.mcap --node standing_controller --set
kp=1200` (the run's kp is 600). The controller's law predicts the change exactly: the command holds
the same posture and the same gravity feed-forward (same recorded sensors in), only its Kp doubles,
so the joint law's PD torque Kp (q_ref - q) doubles. The printed difference says just that.
"""

from __future__ import annotations

import dataclasses
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from walkman_locomotion.control.standing_controller import StandingConfig
from walkman_locomotion.recording import mcap_io
from walkman_locomotion.tools import rerun
from walkman_msgs_py.time import message_stamp_nanoseconds

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[2]
TOPIC, NEW_TOPIC = "/joint_command", "/rerun/joint_command"
KP_RUN, KP_NEW = 600.0, 1200.0


@pytest.fixture(scope="module")
def stand_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    pytest.importorskip("walkman_msgs.msg")
    from walkman_locomotion.orchestrator.progress import Console
    from walkman_locomotion.orchestrator.run import run_scenario
    from walkman_locomotion.scenario.loader import load_scenario

    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "stand.yaml"), duration=1.0)
    out = tmp_path_factory.mktemp("stand_1s")
    summary = run_scenario(scenario, out, console=Console(stream=io.StringIO()))
    assert summary["status"] == "ok", summary
    return out


def test_rerun_standing_controller_with_double_kp(stand_run: Path, tmp_path: Path) -> None:
    original = stand_run / "run.mcap"
    params = yaml.safe_load((stand_run / "params" / "standing_controller.yaml").read_text())
    # the run's gain: the config default (stand.yaml does not set it)
    run_params = params["/standing_controller"]["ros__parameters"]
    assert run_params.get("kp", StandingConfig().kp) == KP_RUN
    out = tmp_path / "rerun.mcap"
    cmd = [
        sys.executable,
        "-m",
        "walkman_locomotion.orchestrator.cli",
        "rerun",
        str(original),
        "--node",
        "standing_controller",
        "--set",
        f"kp={KP_NEW:g}",
        "--out",
        str(out),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    printed = done.stdout + done.stderr
    assert done.returncode == 0, printed[-4000:]
    assert f"mode: lockstep on {TOPIC}" in printed, printed[-4000:]

    old = {message_stamp_nanoseconds(m): m for _, m in mcap_io.iter_decoded(original, [TOPIC])}
    new = [m for _, m in mcap_io.iter_decoded(out, [NEW_TOPIC])]
    states = {
        message_stamp_nanoseconds(m): m
        for _, m in mcap_io.iter_decoded(original, ["/joint_states"])
    }
    assert len(old) >= 990  # 1 s at 1 kHz
    assert len(new) == len(old)  # lockstep: the re-run answered every recorded state once
    pd_ratio = []
    for m in new:
        o = old[message_stamp_nanoseconds(m)]  # matched by stamp: the same tick
        assert list(m.name) == list(o.name)
        np.testing.assert_array_equal(np.asarray(m.kp), KP_NEW)
        np.testing.assert_array_equal(np.asarray(o.kp), KP_RUN)
        np.testing.assert_array_equal(np.asarray(m.kd), np.asarray(o.kd))
        np.testing.assert_array_equal(np.asarray(m.position), np.asarray(o.position))
        np.testing.assert_array_equal(np.asarray(m.velocity), np.asarray(o.velocity))
        # the same sensors in -> the same gravity feed-forward (Pinocchio, deterministic)
        np.testing.assert_allclose(np.asarray(m.effort), np.asarray(o.effort), atol=1e-9)
        state = states[message_stamp_nanoseconds(m)]
        order = [list(state.name).index(n) for n in m.name]
        error = np.asarray(m.position) - np.asarray(state.position)[order]
        pd_new, pd_old = np.asarray(m.kp) * error, np.asarray(o.kp) * error
        big = np.abs(pd_old) > 1e-3
        pd_ratio.extend(pd_new[big] / pd_old[big])
    assert len(pd_ratio) > 100 and np.allclose(pd_ratio, 2.0)  # the PD torque doubles

    # the printed difference: only kp differs, by 600 everywhere
    diff = rerun.compare(original, TOPIC, out, NEW_TOPIC)
    assert (diff.old, diff.new, diff.matched, diff.matched_by) == (
        len(old),
        len(new),
        len(new),
        "stamp",
    )
    changed = {k: v for k, v in diff.fields.items() if v[1] > 1e-9}
    assert set(changed) == {"kp"} and changed["kp"] == pytest.approx((600.0, 600.0))
    assert diff.worst.startswith("kp[") and diff.max_abs == pytest.approx(600.0)
    fields = mcap_io.numeric_fields(new[0])
    n_fields = sum(1 for k in fields if not k.startswith("header.stamp"))  # stamps: the match
    n_joints = len(new[0].name)
    assert diff.rms == pytest.approx(600.0 * np.sqrt(n_joints / n_fields), rel=1e-6)
    lines = printed.splitlines()
    row = next(line for line in lines if line.strip().startswith(TOPIC))
    assert f"{diff.rms:.3g}" in row and str(len(new)) in row and "(by stamp)" in row
    kp_rows = [line.split() for line in lines if line.strip().startswith("kp ")]
    assert kp_rows == [["kp", "600", "600"]], printed[-2000:]
    assert not any(line.strip().startswith(("effort", "position", "kd ")) for line in lines)
