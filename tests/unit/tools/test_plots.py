"""The report's plots from a small synthetic MCAP (ROS 2 profile, CDR, schemas from .msg files)."""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap_ros2.writer import Writer

from walkman_locomotion.tools.report import plots, report
from walkman_locomotion.tools.report.figures import footholds
from walkman_locomotion.tools.report.series import load_run

ROOT = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").exists())
SHARE = Path(sys.prefix) / "share"
LOCAL_MSGS = ROOT / "walkman_msgs_py" / "walkman_msgs" / "msg"
PRIMITIVES = {
    "bool",
    "byte",
    "char",
    "float32",
    "float64",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "int64",
    "uint64",
    "string",
    "wstring",
}
SEPARATOR = "=" * 80


def _msg_file(pkg: str, name: str) -> Path:
    path = SHARE / pkg / "msg" / f"{name}.msg"
    if not path.exists() and pkg == "walkman_msgs":
        path = LOCAL_MSGS / f"{name}.msg"
    return path


def _dependencies(pkg: str, text: str) -> list[str]:
    deps = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or "=" in line.split()[1]:
            continue
        ftype = re.sub(r"(\[.*\]|<=\d+)$", "", line.split()[0])
        if ftype in PRIMITIVES or re.match(r"^(w?string)<=", line.split()[0]):
            continue
        if ftype == "Header":
            deps.append("std_msgs/Header")
        elif "/" in ftype:
            deps.append(ftype.replace("/msg/", "/"))
        else:
            deps.append(f"{pkg}/{ftype}")
    return deps


def schema_text(type_name: str) -> str:
    """The ROS 2 concatenated message definition of 'pkg/msg/Name' (what a recorder writes)."""
    pkg, _, name = type_name.split("/")
    main = _msg_file(pkg, name).read_text()
    seen: list[str] = []
    todo = _dependencies(pkg, main)
    while todo:
        dep = todo.pop(0)
        if dep in seen:
            continue
        seen.append(dep)
        dpkg, dname = dep.split("/")
        todo.extend(_dependencies(dpkg, _msg_file(dpkg, dname).read_text()))
    parts = [main]
    for dep in seen:
        dpkg, dname = dep.split("/")
        parts.append(f"{SEPARATOR}\nMSG: {dep}\n{_msg_file(dpkg, dname).read_text()}")
    return "\n".join(parts)


def _stamp(t: float) -> dict:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _xyz(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _pose(p, q=(0.0, 0.0, 0.0, 1.0)) -> dict:
    return {"position": _xyz(p), "orientation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]}}


NAMES = (
    "LHipLat",
    "LHipYaw",
    "LHipSag",
    "LKneeSag",
    "LAnkSag",
    "LAnkLat",
    "RHipLat",
    "RHipYaw",
    "RHipSag",
    "RKneeSag",
    "RAnkSag",
    "RAnkLat",
)


def _walk(t: float) -> dict:
    """A fake walk: CoM sways in y and moves in x, feet alternate, the ZMP jumps between feet."""
    step = int(t / 0.5)
    left_down = step % 2 == 0
    com = np.array([0.1 * t, 0.05 * math.sin(math.pi * t / 0.5), 1.0])
    zmp = np.array([0.1 * t, 0.09 if left_down else -0.09, 0.0])
    left = np.array([0.1 * (step // 2) * 2 * 0.5, 0.1, 0.0])
    right = np.array([0.1 * ((step + 1) // 2) * 2 * 0.5 - 0.05, -0.1, 0.0])
    return {
        "com": com,
        "zmp": zmp,
        "left": left,
        "right": right,
        "contact": (left_down or step == 0, True),
    }


def write_synthetic_run(
    path: Path, duration: float = 2.0, rate: float = 200.0, walking: bool = True
) -> None:
    """A run with sensors, ground truth, and (walking=True) reference, estimate and diagnostics."""
    types = {
        "/joint_states": "sensor_msgs/msg/JointState",
        "/imu": "sensor_msgs/msg/Imu",
        "/l_foot_ft": "geometry_msgs/msg/WrenchStamped",
        "/r_foot_ft": "geometry_msgs/msg/WrenchStamped",
        "/ground_truth/odom": "nav_msgs/msg/Odometry",
        "/robot_description": "std_msgs/msg/String",
    }
    if walking:
        types |= {
            "/wbc/reference": "walkman_msgs/msg/LocomotionReference",
            "/estimated_state": "walkman_msgs/msg/EstimatedState",
            "/wbc/diagnostics": "walkman_msgs/msg/WbcDiagnostics",
        }
    with path.open("wb") as stream, Writer(stream) as writer:
        schemas = {
            topic: writer.register_msgdef(t.replace("/msg/", "/"), schema_text(t))
            for topic, t in types.items()
        }
        writer.write_message(
            "/robot_description", schemas["/robot_description"], {"data": "<robot/>"}, log_time=0
        )
        for k in range(int(duration * rate)):
            t = k / rate
            ns = int(round(t * 1e9))
            header = {"stamp": _stamp(t), "frame_id": ""}
            w = _walk(t)
            msgs = {
                "/joint_states": {
                    "header": header,
                    "name": list(NAMES),
                    "position": [0.1 * math.sin(t + i) for i in range(12)],
                    "velocity": [0.0] * 12,
                    "effort": [100.0 * math.sin(3 * t + i) for i in range(12)],
                },
                "/imu": {
                    "header": {**header, "frame_id": "imu_link"},
                    "orientation": {"x": 0.01 * math.sin(t), "y": 0.0, "z": 0.0, "w": 1.0},
                    "linear_acceleration": _xyz((0.0, 0.0, 9.81)),
                },
                "/l_foot_ft": {
                    "header": {**header, "frame_id": "l_foot_ft"},
                    "wrench": {
                        "force": _xyz((0, 0, 600 + 100 * math.sin(t))),
                        "torque": _xyz((0, 0, 0)),
                    },
                },
                "/r_foot_ft": {
                    "header": {**header, "frame_id": "r_foot_ft"},
                    "wrench": {
                        "force": _xyz((0, 0, 600 - 100 * math.sin(t))),
                        "torque": _xyz((0, 0, 0)),
                    },
                },
                "/ground_truth/odom": {
                    "header": {**header, "frame_id": "world"},
                    "child_frame_id": "base_link",
                    "pose": {"pose": _pose((0.1 * t, 0.0, 1.05 - 0.01 * t))},
                },
            }
            if walking:
                odom = {**header, "frame_id": "odom"}
                msgs["/wbc/reference"] = {
                    "header": odom,
                    "com_position": _xyz(w["com"]),
                    "zmp": _xyz(w["zmp"]),
                    "base_orientation": {"w": 1.0},
                    "left_foot_pose": _pose(w["left"]),
                    "right_foot_pose": _pose(w["right"]),
                    "left_contact": w["contact"][0],
                    "right_contact": w["contact"][1],
                }
                msgs["/estimated_state"] = {
                    "header": odom,
                    "base_pose": _pose(w["com"] + [0, 0, 0.05]),
                    "com_position": _xyz(w["com"] + 0.005),
                    "left_sole_pose": _pose(w["left"] + 0.002),
                    "right_sole_pose": _pose(w["right"] - 0.002),
                    "left_contact": w["contact"][0],
                    "right_contact": w["contact"][1],
                }
                msgs["/wbc/diagnostics"] = {
                    "header": odom,
                    "status": 1 if k == 50 else 0,
                    "dynamics_time": 1e-4,
                    "assembly_time": 2e-4,
                    "solve_time": 3e-4 + 1e-4 * math.sin(t),
                    "qp_iterations": 5,
                    "task_names": ["com"],
                    "task_errors": [0.01],
                    "com_position": _xyz(w["com"] + 0.005),
                    "com_desired": _xyz(w["com"]),
                    "cop_left": _xyz(w["left"] + [0.01, 0.01, 0]),
                    "cop_right": _xyz(w["right"]),
                    "zmp_measured": _xyz(w["zmp"] + 0.01),
                    "zmp_desired": _xyz(w["zmp"]),
                    "left_contact": w["contact"][0],
                    "right_contact": w["contact"][1],
                }
            for topic, msg in msgs.items():
                writer.write_message(topic, schemas[topic], msg, log_time=ns, publish_time=ns)


def _assert_png(path: Path, min_bytes: int = 15_000) -> None:
    import matplotlib.image

    assert path.is_file(), path
    assert path.stat().st_size > min_bytes, f"{path} is only {path.stat().st_size} bytes"
    img = matplotlib.image.imread(path)
    assert img.shape[0] > 200 and img.shape[1] > 400
    # non-trivial: a good part of the pixels is not background white
    assert np.mean(np.any(img[..., :3] < 0.9, axis=-1)) > 0.02


@pytest.fixture(scope="module")
def walk_mcap(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("walk") / "run.mcap"
    write_synthetic_run(path)
    return path


def test_schema_text_has_nested_definitions() -> None:
    text = schema_text("walkman_msgs/msg/WbcDiagnostics")
    assert "MSG: std_msgs/Header" in text and "MSG: builtin_interfaces/Time" in text
    assert "MSG: geometry_msgs/Wrench" in text and "MSG: geometry_msgs/Vector3" in text


def test_load_run_decodes_and_decimates(walk_mcap: Path) -> None:
    run = load_run(walk_mcap, max_rate=50.0)
    js = run.series["/joint_states"]
    assert js.names == NAMES
    assert 95 <= len(js) <= 101  # 2 s at 50 Hz out of 200 Hz
    assert run.counts["/joint_states"] == 400
    assert len(run.series["/wbc/diagnostics"]) == 400  # full rate: solve-time spikes kept
    assert js["tau"].shape == (len(js), 12)
    np.testing.assert_allclose(np.diff(js.t), 0.02, atol=1e-9)
    assert run.texts["/robot_description"] == "<robot/>"
    ref = run.series["/wbc/reference"]
    np.testing.assert_allclose(ref["p_com"][:, 0], 0.1 * ref.t, atol=1e-12)


def test_walk_run_writes_every_figure(walk_mcap: Path, tmp_path: Path) -> None:
    assert plots.main([str(walk_mcap), "--out", str(tmp_path)]) == 0
    for name in (
        "tracking",
        "lateral",
        "com_zmp",
        "support_polygon",
        "joint_torques",
        "solve_times",
        "pelvis_height",
        "foot_forces",
        "imu",
    ):
        _assert_png(tmp_path / f"{name}.png")


def test_stand_run_skips_planner_figures(tmp_path: Path, capsys) -> None:
    mcap = tmp_path / "run.mcap"
    write_synthetic_run(mcap, duration=1.0, walking=False)
    outcomes, ctx = plots.plot_run(mcap, tmp_path / "figures")
    written = {o.name for o in outcomes if o.path}
    skipped = {o.name: o.reason for o in outcomes if not o.path}
    assert written == {"joint_torques", "pelvis_height", "foot_forces", "imu"}
    assert set(skipped) == {"tracking", "lateral", "com_zmp", "support_polygon", "solve_times"}
    assert "/wbc/diagnostics" in skipped["solve_times"]
    assert ctx.variant == "lower_body" and ctx.effort_limit["LKneeSag"] > 0
    for name in written:
        _assert_png(tmp_path / "figures" / f"{name}.png", min_bytes=10_000)


def test_footholds_one_per_contact_interval() -> None:
    t = np.arange(10.0)
    contact = np.array([1, 1, 1, 0, 0, 1, 1, 1, 1, 0])
    p = np.zeros((10, 3))
    p[5:, 0] = 0.3
    q = np.tile([0.0, 0.0, 0.0, 1.0], (10, 1))
    holds = footholds(t, p, q, contact)
    assert [h[0][0] for h in holds] == [0.0, 0.3]


def test_write_report_embeds_figures_and_criteria(walk_mcap: Path, tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "run.mcap").write_bytes(walk_mcap.read_bytes())
    summary = {
        "scenario": "walk_synthetic",
        "passed": False,
        "duration": 2.0,
        "criteria": [
            {"metric": "distance_walked", "value": 0.2, "min": 0.5, "max": None, "passed": False},
            {"metric": "fall", "value": 0.0, "max": 0.0, "passed": True},
        ],
    }
    (run_dir / "summary.json").write_text(json.dumps(summary))
    path = report.write_report(run_dir, snapshots=False)
    text = path.read_text()
    assert path == run_dir / "report.md"
    assert "walk_synthetic" in text and "FAIL" in text and "distance_walked" in text
    assert "![tracking](figures/tracking.png)" in text
    assert (run_dir / "figures" / "com_zmp.png").is_file()


def test_write_report_without_summary_says_so(tmp_path: Path) -> None:
    write_synthetic_run(tmp_path / "run.mcap", duration=0.5, walking=False)
    text = report.write_report(tmp_path, snapshots=False).read_text()
    assert "no summary.json" in text
    assert "skipped" in text.lower() and "/wbc/reference" in text


def test_truncated_recording_still_plots(walk_mcap: Path, tmp_path: Path) -> None:
    """A recorder killed mid-run leaves no summary: the complete chunks are still read."""
    data = walk_mcap.read_bytes()
    cut = tmp_path / "run.mcap"
    cut.write_bytes(data[: int(0.7 * len(data))])
    run = load_run(cut)
    assert 0 < len(run.series["/joint_states"]) < len(load_run(walk_mcap).series["/joint_states"])
    outcomes = plots.make_figures(run, tmp_path / "figures")
    assert any(o.path for o in outcomes)


def test_snapshot_strip_renders_or_says_why(walk_mcap: Path, tmp_path: Path) -> None:
    from walkman_locomotion.tools.report.snapshots import render_strip

    out = tmp_path / "snapshots.png"
    written, reason = render_strip(walk_mcap, out, count=3)
    if not written:
        assert reason, "a skipped strip must say why"
        pytest.skip(f"no offscreen GL here: {reason}")
    _assert_png(out, min_bytes=5_000)
