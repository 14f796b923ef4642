"""Foot boxes, the support rectangle, export and the CLI of walkman_description."""

import itertools
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_description import cli

SIDES = {"left": ("LFoot", "l_sole"), "right": ("RFoot", "r_sole")}


def test_sole_rectangle_matches_the_foot_corner_frames() -> None:
    # The original's corner frames in the sole frame: x = +-0.16, left y in {-0.07, 0.09}.
    assert wd.sole_rectangle("left") == pytest.approx((-0.16, 0.16, -0.07, 0.09), abs=1e-15)
    assert wd.sole_rectangle("right") == pytest.approx((-0.16, 0.16, -0.09, 0.07), abs=1e-15)
    assert wd.sole_rectangle("left", wd.NARROW_FOOT_SIZE) == pytest.approx((-0.16, 0.16, 0.0, 0.02))
    assert wd.sole_rectangle("right", (0.2, 0.1)) == pytest.approx((-0.1, 0.1, -0.06, 0.04))


def collision_geoms(model: mujoco.MjModel) -> list[int]:
    return [i for i in range(model.ngeom) if model.geom_contype[i] or model.geom_conaffinity[i]]


@pytest.mark.parametrize("foot_size", [wd.DEFAULT_FOOT_SIZE, wd.NARROW_FOOT_SIZE])
@pytest.mark.parametrize("variant", wd.VARIANTS)
def test_mjcf_foot_boxes_lie_on_the_soles(variant: str, foot_size: tuple[float, float]) -> None:
    model = wd.load_mujoco(variant, foot_size)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    geoms = collision_geoms(model)
    assert sorted(model.body(model.geom_bodyid[g]).name for g in geoms) == ["LFoot", "RFoot"]
    for side, (foot, sole) in SIDES.items():
        geom = next(g for g in geoms if model.body(model.geom_bodyid[g]).name == foot)
        assert model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_BOX
        np.testing.assert_allclose(2 * model.geom_size[geom], [*foot_size, 0.015], rtol=1e-12)
        R_ws, p_ws = data.site(sole).xmat.reshape(3, 3), data.site(sole).xpos
        R_wg, p_wg = data.geom_xmat[geom].reshape(3, 3), data.geom_xpos[geom]
        corners = [
            R_ws.T @ (p_wg + R_wg @ (np.array([sx, sy, -1.0]) * model.geom_size[geom]) - p_ws)
            for sx, sy in itertools.product((-1.0, 1.0), repeat=2)
        ]
        x_min, x_max, y_min, y_max = wd.sole_rectangle(side, foot_size)
        np.testing.assert_allclose(np.min(corners, axis=0), [x_min, y_min, 0.0], atol=1e-12)
        np.testing.assert_allclose(np.max(corners, axis=0), [x_max, y_max, 0.0], atol=1e-12)


@pytest.mark.parametrize("foot_size", [wd.DEFAULT_FOOT_SIZE, wd.NARROW_FOOT_SIZE])
def test_urdf_collision_is_the_foot_boxes(foot_size: tuple[float, float]) -> None:
    robot = ET.fromstring(wd.urdf_string("lower_body", foot_size))
    collisions = {link.get("name"): link.findall("collision") for link in robot.iter("link")}
    assert {name for name, c in collisions.items() if c} == {"LFoot", "RFoot"}
    for side, (foot, _) in SIDES.items():
        (collision,) = collisions[foot]
        size = [float(v) for v in collision.find("geometry/box").get("size").split()]
        xyz = [float(v) for v in collision.find("origin").get("xyz").split()]
        np.testing.assert_allclose(size, [*foot_size, 0.015], rtol=1e-12)
        y_center = 0.01 if side == "left" else -0.01
        np.testing.assert_allclose(xyz, [0.0, y_center, -0.1435 + 0.0075], atol=1e-15)


def test_narrow_feet_change_only_the_boxes() -> None:
    wide, narrow = wd.load_mujoco(), wd.load_mujoco(foot_size=wd.NARROW_FOOT_SIZE)
    assert wide.ngeom == narrow.ngeom
    np.testing.assert_array_equal(wide.body_mass, narrow.body_mass)
    np.testing.assert_array_equal(wide.site_pos, narrow.site_pos)
    assert wd.joint_names() == tuple(wd.load_pinocchio(foot_size=wd.NARROW_FOOT_SIZE).names[2:])


def check_exported(directory: Path, variant: str, foot_size: tuple[float, float]) -> None:
    urdf, mjcf = directory / f"walkman_{variant}.urdf", directory / f"walkman_{variant}.xml"
    pmodel = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    mmodel = mujoco.MjModel.from_xml_path(str(mjcf))
    assert tuple(pmodel.names[2:]) == wd.joint_names(variant)
    assert pin.computeTotalMass(pmodel) == pytest.approx(mujoco.mj_getTotalmass(mmodel), abs=1e-12)
    foot = collision_geoms(mmodel)[0]
    np.testing.assert_allclose(2 * mmodel.geom_size[foot, :2], foot_size)
    assert urdf.read_text() == wd.urdf_string(variant, foot_size)


@pytest.mark.parametrize("variant", wd.VARIANTS)
def test_export_writes_files_that_reload(tmp_path: Path, variant: str) -> None:
    paths = wd.export(variant, tmp_path / "out")
    assert [p.name for p in paths] == [f"walkman_{variant}.urdf", f"walkman_{variant}.xml"]
    check_exported(tmp_path / "out", variant, wd.DEFAULT_FOOT_SIZE)


def test_export_rejects_bad_arguments_before_writing(tmp_path: Path) -> None:
    with pytest.raises(wd.DescriptionError):
        wd.export("lower_body", tmp_path / "out", foot_size=(0.0, 0.1))
    assert not (tmp_path / "out").exists()


def test_cli_export(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["export", "--variant", "lower_body", "--foot-size", "0.32", "0.02", str(tmp_path)]
    assert cli.main(argv) == 0
    assert capsys.readouterr().out.split() == [
        str(tmp_path / "walkman_lower_body.urdf"),
        str(tmp_path / "walkman_lower_body.xml"),
    ]
    check_exported(tmp_path, "lower_body", (0.32, 0.02))
    with pytest.raises(SystemExit) as exc:
        cli.main(["export", "--variant", "upper_body", str(tmp_path)])
    assert exc.value.code == 2
