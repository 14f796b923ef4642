"""`walkman run scenarios/stand.yaml` is Foxglove-ready: URDF, /tf of all links, /tf_static.

Checked with rosbags (an independent reader, from the schemas embedded in the file) and against the
physics: the soles the tf tree puts in `world` lie on the floor.
"""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from rosbags.highlevel import AnyReader

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ROOT = pathlib.Path(__file__).resolve().parents[2]
NS = 1e-9


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[pathlib.Path, dict]:
    out = tmp_path_factory.mktemp("stand_foxglove")
    cmd = [
        sys.executable,
        "-m",
        "walkman_locomotion.orchestrator.cli",
        "run",
        str(ROOT / "scenarios" / "stand.yaml"),
        "--out",
        str(out),
        "--quiet",
        "--timeout",
        "400",
    ]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return out / "run.mcap", json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def recording(run) -> dict:
    """Everything the 3D panel needs, decoded by rosbags: every message of the file decodes."""
    path, _ = run
    tf: dict[tuple[str, str], list[tuple[float, pin.SE3]]] = {}
    static: dict[tuple[str, str], pin.SE3] = {}
    urdf, counts = [], {}
    with AnyReader([path]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        types = {c.topic: c.msgtype for c in reader.connections}
        for c, t, raw in reader.messages():
            msg = reader.deserialize(raw, c.msgtype)
            if c.topic == "/robot_description":
                urdf.append(msg.data)
            elif c.topic in ("/tf", "/tf_static"):
                for x in msg.transforms:
                    v, r = x.transform.translation, x.transform.rotation
                    T = pin.XYZQUATToSE3(np.array([v.x, v.y, v.z, r.x, r.y, r.z, r.w]))
                    stamp = x.header.stamp.sec + x.header.stamp.nanosec * NS
                    assert c.topic == "/tf_static" or stamp == pytest.approx(t * NS, abs=1e-9)
                    key = (x.header.frame_id, x.child_frame_id)
                    if c.topic == "/tf_static":
                        static[key] = T
                    else:
                        tf.setdefault(key, []).append((stamp, T))
    return {"counts": counts, "types": types, "urdf": urdf, "tf": tf, "static": static}


def test_robot_description_tf_and_tf_static_are_recorded(recording) -> None:
    counts, types = recording["counts"], recording["types"]
    assert (
        counts["/robot_description"] == 1 and types["/robot_description"] == "std_msgs/msg/String"
    )
    assert counts["/tf_static"] == 1 and types["/tf"] == types["/tf_static"] == (
        "tf2_msgs/msg/TFMessage"
    )


def test_every_urdf_link_is_in_the_tree_with_its_urdf_parent(recording) -> None:
    xml = ET.fromstring(recording["urdf"][0])
    joints = {
        (j.find("parent").get("link"), j.find("child").get("link")): j.get("type")
        for j in xml.findall("joint")
    }
    edges = set(recording["tf"]) | set(recording["static"])
    assert {e for e in joints if joints[e] == "fixed"} == set(recording["static"])
    assert {e for e in joints if joints[e] != "fixed"} | {
        ("odom", "base_link"),
        ("world", "odom"),
    } == set(recording["tf"])
    children = [c for _, c in edges]
    assert sorted(children) == sorted({c for _, c in edges}), "a frame with two parents"
    links = {e.get("name") for e in xml.findall("link")}
    assert links | {"odom"} == set(children)  # every link, the URDF root base_link under odom


def test_tf_is_decimated_to_100_hz_of_sim_time(recording, run) -> None:
    _, summary = run
    for edge, samples in recording["tf"].items():
        t = np.array([s for s, _ in samples])
        assert np.all(np.diff(t) > 0), edge
        rate = (len(t) - 1) / (t[-1] - t[0])
        assert rate == pytest.approx(100.0, rel=0.02), edge
        assert t[-1] == pytest.approx(summary["sim_duration"], abs=0.011), edge


def test_the_soles_of_the_tf_tree_stand_on_the_floor(recording) -> None:
    tf, static = recording["tf"], recording["static"]
    parent = {c: p for p, c in list(tf) + list(static)}

    def at(t: float, frame: str) -> pin.SE3:
        """world -> frame at sim time t (the latest sample of each edge at or before t)."""
        T = pin.SE3.Identity()
        while frame != "world":
            key = (parent[frame], frame)
            if key in static:
                T_edge = static[key]
            else:
                T_edge = [T for s, T in tf[key] if s <= t + 1e-9][-1]
            T, frame = T_edge * T, parent[frame]
        return T

    for t in (1.0, 4.0):
        for sole in ("l_sole", "r_sole"):
            T = at(t, sole)
            assert abs(T.translation[2]) < 0.01, (t, sole, T.translation)  # [m] on the floor
            assert np.dot(T.rotation[:, 2], [0, 0, 1]) > 0.99  # flat
        base = at(t, "base_link").translation[2]
        assert 0.8 < base < 1.3, base  # [m] the pelvis is up
