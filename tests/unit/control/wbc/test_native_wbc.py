"""The compiled WBC tick (control/native/) against the Python QP and estimator it stands in for."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.wbc.config import WbcConfig, WbcQpConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_locomotion.control.wbc.native import kernel
from walkman_locomotion.control.wbc.native.estimator import NativeBaseStateEstimator
from walkman_locomotion.control.wbc.native.qp import NativeWbcQP
from walkman_locomotion.control.wbc.qp import WbcQP
from walkman_locomotion.control.wbc.tasks import WbcTargets
from walkman_locomotion.estimation.base_state import BaseStateEstimator
from walkman_locomotion.estimation.config import EstimatorConfig
from walkman_locomotion.exceptions import EstimationError, InfeasibleQP
from walkman_locomotion.model.robot_model import LOCAL, RobotModel
from walkman_msgs_py.records import (
    FootTarget,
    ImuRecord,
    JointStateRecord,
    LocomotionReferenceRecord,
    Pose,
    SensorReadings,
    WrenchRecord,
)


@pytest.fixture(scope="module")
def library():  # noqa: ANN201
    lib = kernel.load()
    assert lib is not None, "the native kernel did not build here (a C++ compiler is installed)"
    return lib


def test_the_controller_runs_the_kernel_unless_told_not_to(library) -> None:  # noqa: ANN001
    native = WholeBodyController(WbcConfig())
    assert isinstance(native.qp, NativeWbcQP)
    assert isinstance(native.estimator, NativeBaseStateEstimator)
    python = WholeBodyController(WbcConfig(native=False))
    assert type(python.qp) is WbcQP and type(python.estimator) is BaseStateEstimator


# -- the QP on fixed states ---------------------------------------------------------------------


def _pair(variant: str, config: WbcQpConfig, library, seed: int = 0):  # noqa: ANN001, ANN202
    model = wd.load_pinocchio(variant)
    rects = (wd.sole_rectangle("left"), wd.sole_rectangle("right"))
    python_robot, native_robot = RobotModel(model), RobotModel(model)
    python = WbcQP(config, python_robot, rects)
    native = NativeWbcQP(config, native_robot, rects, library)
    q, _ = wd.standing_configuration(variant)
    q = q.copy()
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.02, -0.03, 0.2)).coeffs()
    rng = np.random.default_rng(seed)
    v = 0.1 * rng.standard_normal(python_robot.nv)
    python_robot.update(q, v)
    J = np.vstack([python_robot.jacobian(f, LOCAL) for f in python.sole_ids])  # noqa: N806
    v -= np.linalg.pinv(J) @ (J @ v)
    v += 0.01 * rng.standard_normal(len(v))  # the soles not quite still either
    return python_robot, python, native, q, v


def _targets(robot: RobotModel, q: np.ndarray, contact: tuple[bool, bool], k: int) -> WbcTargets:
    robot.update(q, np.zeros(robot.nv))
    feet = []
    for i, name in enumerate(("l_sole", "r_sole")):
        T = robot.placement(robot.frame_id(name))  # noqa: N806
        lift = np.array([0.02 * k, 0.01, 0.05]) if not contact[i] else np.zeros(3)
        quat = pin.Quaternion(pin.rpy.rpyToMatrix(0.0, 0.1, 0.05 * k) @ T.rotation).coeffs()
        feet.append(
            FootTarget(
                Pose(T.translation + lift, quat.copy()),
                np.array([0.1, 0.0, 0.2, 0.0, 0.1, 0.0]),
                np.array([0.0, 1.0, -2.0, 0.3, 0.0, 0.0]),
            )
        )
    return WbcTargets(
        robot.p_com + np.array([0.01, -0.02 * k, -0.01]), np.array([0.05, 0.0, -0.02]),
        np.array([0.2, -0.1, 0.3]), pin.rpy.rpyToMatrix(0.01, 0.02, 0.1), tuple(feet),  # type: ignore[arg-type]
        contact, q[7:] + 0.05)  # fmt: skip


CASES = {
    "defaults": WbcQpConfig(),
    "joint limits": WbcQpConfig(joint_limit_horizon=0.05, joint_limit_margin=0.3),
    "contact damping": WbcQpConfig(contact_damping=20.0),
    "weights": WbcQpConfig(
        w_com_y=0.1, torque_weight_joints=("LAnkLat", "RAnkLat"), torque_weights=(1.0, 2.0)
    ),
    "full QP": WbcQpConfig(eliminate_equalities=False),
}


@pytest.mark.parametrize("variant", ["lower_body", "full_body"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_native_qp_assembles_and_solves_what_the_python_qp_does(variant, case, library) -> None:  # noqa: ANN001
    """Same problem matrices, same solution, tick after tick (warm starts), on every contact set:
    double support, each single support (swing-foot task, zero wrench), back to double."""
    robot, python, native, q, v = _pair(variant, CASES[case], library)
    sequence = [(True, True), (True, False), (True, False), (False, True), (True, True)]
    for k, contact in enumerate(sequence):
        targets = _targets(RobotModel(robot.model), q, contact, k)
        robot.update(q, v)
        expected = python.solve(q, v, targets)
        native.update_model(q, v)
        got = native.solve(q, v, targets)
        for key, value in python.problem.items():
            np.testing.assert_allclose(
                native.problem[key],
                value,
                rtol=1e-9,
                atol=1e-9,
                err_msg=f"{key} at tick {k}, contact {contact}",
            )
        scale = np.abs(expected.tau).max()
        np.testing.assert_allclose(got.tau, expected.tau, atol=1e-7 * scale)
        np.testing.assert_allclose(got.wrenches, expected.wrenches, atol=1e-7 * scale)
        np.testing.assert_allclose(got.a, expected.a, atol=1e-7 * np.abs(expected.a).max())
        np.testing.assert_allclose(got.task_errors, expected.task_errors, atol=1e-12)
        assert abs(got.iterations - expected.iterations) <= 2  # rounding (FMA) moves a step
        for T_native, T_python in zip(native.soles(), python.soles(), strict=True):  # noqa: N806
            np.testing.assert_allclose(T_native.homogeneous, T_python.homogeneous, atol=1e-12)
        y, z = native.multipliers()
        y_ref, z_ref = python.multipliers()
        np.testing.assert_allclose(z, z_ref, atol=1e-6 * max(1.0, np.abs(z_ref).max()))
        np.testing.assert_allclose(y, y_ref, atol=1e-6 * max(1.0, np.abs(y_ref).max()))
        q = pin.integrate(robot.model, q, 0.002 * v)
        v = v + 0.002 * expected.a


def test_native_rank_deficient_equalities_are_solved_by_the_full_qp(library, monkeypatch) -> None:  # noqa: ANN001
    """Both fall back to the full QP where A is taken as rank-deficient (here: every A)."""
    from walkman_locomotion.control.wbc import equality_elimination

    monkeypatch.setattr(equality_elimination, "RANK_TOLERANCE", 1.0)
    robot, python, native, q, v = _pair("lower_body", WbcQpConfig(), library)
    native._kernel.set({"rank_tolerance": 1.0})
    for k, contact in enumerate([(True, True), (False, True), (True, True)]):
        targets = _targets(RobotModel(robot.model), q, contact, k)
        robot.update(q, v)
        expected = python.solve(q, v, targets)
        got = native.solve(q, v, targets)
        assert not python._eliminated
        scale = np.abs(expected.tau).max()
        np.testing.assert_allclose(got.tau, expected.tau, atol=1e-7 * scale)
        y, _ = native.multipliers()
        y_ref, _ = python.multipliers()
        np.testing.assert_allclose(y, y_ref, atol=1e-6 * max(1.0, np.abs(y_ref).max()))


def test_native_orientation_rows_of_a_frame_off_the_base(library) -> None:  # noqa: ANN001
    """The general Cartesian rows (Jacobian, velocity, drift) the pelvis does not need."""
    robot, python, native, q, v = _pair("lower_body", WbcQpConfig(), library)
    python.tasks[1].on_base = False
    native._kernel.set({"base_on_base": 0.0})
    targets = _targets(RobotModel(robot.model), q, (True, True), 1)
    robot.update(q, v)
    python.solve(q, v, targets)
    native.solve(q, v, targets)
    for key, value in python.problem.items():
        np.testing.assert_allclose(native.problem[key], value, rtol=1e-9, atol=1e-9, err_msg=key)


def test_native_infeasible_qp_raises_with_the_problem_and_recovers(library) -> None:  # noqa: ANN001
    bad = WbcQpConfig(torque_limit_scale=0.01, min_normal_force=2000.0)
    robot, _, native, q, v = _pair("lower_body", bad, library)
    targets = _targets(RobotModel(robot.model), q, (True, True), 0)
    with pytest.raises(InfeasibleQP, match="PROXQP_") as info:
        native.solve(q, v, targets)
    assert info.value.problem["H"].shape == (native.n_x, native.n_x)
    assert np.isfinite(info.value.problem["H"]).all()
    native._kernel.set({"min_normal_force": 50.0, "tau_max": robot.tau_max})
    native._contact = None
    native.solve(q, v, dataclasses.replace(targets, contact=(True, False)))  # cold again: solved
    native.solve(q, v, targets)


# -- the estimator ------------------------------------------------------------------------------


def _readings(model: pin.Model, q: np.ndarray, v: np.ndarray, fz: tuple[float, float],
              t: float, rng: np.random.Generator) -> SensorReadings:  # fmt: skip
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    imu = model.frames[model.getFrameId("imu_link")]
    quat = pin.Quaternion(data.oMf[model.getFrameId("imu_link")].rotation).coeffs().copy()
    names = wd.joint_names("lower_body")
    joints = JointStateRecord(t, names, q[7:].copy(), v[6:].copy(), np.zeros(len(names)))
    ft = tuple(
        WrenchRecord(t, f"{s}_foot_ft", np.array([5.0, -3.0, f]) + rng.standard_normal(3),
                     rng.standard_normal(3))
        for s, f in zip("lr", fz, strict=True)
    )  # fmt: skip
    omega = imu.placement.rotation.T @ v[3:6]
    return SensorReadings(t, joints, ImuRecord(t, quat, omega), ft[0], ft[1])


@pytest.mark.parametrize("cutoff", [0.0, 20.0])
def test_native_estimator_estimates_what_the_python_one_does(cutoff, library) -> None:  # noqa: ANN001
    """Through every contact change: both feet, left, flight (dead reckoning), right, both, and
    after a reset."""
    model = wd.load_pinocchio("lower_body")
    config = EstimatorConfig(velocity_cutoff=cutoff)
    python = BaseStateEstimator(config, RobotModel(model), 0.001)
    native = NativeBaseStateEstimator(config, RobotModel(model), 0.001, library)
    rng = np.random.default_rng(3)
    q, _ = wd.standing_configuration("lower_body")
    q = q.copy()
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.05, -0.04, 0.3)).coeffs()
    phases = [(600.0, 600.0)] * 5 + [(900.0, 50.0)] * 5 + [(10.0, 5.0)] * 5
    phases += [(60.0, 900.0)] * 5 + [(500.0, 500.0)] * 5
    for k, fz in enumerate(phases * 2):
        if k == len(phases):
            python.reset()
            native.reset()
        v = 0.3 * rng.standard_normal(model.nv)
        q = pin.integrate(model, q, 0.001 * v)
        readings = _readings(model, q, v, fz, 0.001 * k, rng)
        expected, got = python.step(readings), native.step(readings)
        assert got.contact == expected.contact
        np.testing.assert_allclose(got.q, expected.q, atol=1e-12, err_msg=f"tick {k}")
        np.testing.assert_allclose(got.v, expected.v, atol=1e-12)
        np.testing.assert_allclose(got.wrenches, expected.wrenches, atol=1e-12)
        e, g = expected.record, got.record
        for a, b in [(e.base.position, g.base.position), (e.base.quat, g.base.quat),
                     (e.v_base, g.v_base), (e.omega_base, g.omega_base), (e.p_com, g.p_com),
                     (e.v_com, g.v_com), (e.soles[0].position, g.soles[0].position),
                     (e.soles[1].position, g.soles[1].position)]:  # fmt: skip
            np.testing.assert_allclose(b, a, atol=1e-12)
        for i in range(2):  # the same rotation (a quaternion and its negative are one)
            dot = abs(float(np.dot(e.soles[i].quat, g.soles[i].quat)))
            assert dot == pytest.approx(1.0, abs=1e-12)
        assert g.contact == e.contact and g.t == e.t
    assert native.contacts.contact == python.contacts.contact


def test_native_estimator_rejects_non_finite_input_as_the_python_one(library) -> None:  # noqa: ANN001
    model = wd.load_pinocchio("lower_body")
    native = NativeBaseStateEstimator(EstimatorConfig(), RobotModel(model), 0.001, library)
    q, _ = wd.standing_configuration("lower_body")
    readings = _readings(model, q, np.zeros(model.nv), (500.0, 500.0), 0.0,
                         np.random.default_rng(0))  # fmt: skip
    native.step(readings)
    bad = dataclasses.replace(
        readings, imu=dataclasses.replace(readings.imu, omega_imu=np.array([0.0, np.nan, 0.0]))
    )
    with pytest.raises(EstimationError, match="IMU angular velocity"):
        native.step(bad)
    native.step(readings)  # and goes on


# -- the controller, closed loop ----------------------------------------------------------------


def test_native_controller_commands_what_the_python_one_does_in_the_loop(library) -> None:  # noqa: ANN001
    """The Python controller drives WALK-MAN in MuJoCo (stance, then a lateral CoM sway); the
    native one, fed the same readings and references, answers with the same commands (its App. A
    command integrated in the kernel)."""
    from walkman_sim_bridge.config import SimConfig
    from walkman_sim_bridge.simulator import MujocoSimulator

    sim = MujocoSimulator(SimConfig())
    python = WholeBodyController(WbcConfig(native=False))
    native = WholeBodyController(WbcConfig())
    readings = sim.reset()
    worst = 0.0
    try:
        for k in range(900):
            reference = None
            if k >= 300 and python.stance is not None:
                s = python.stance.targets
                y = 0.03 * np.sin(2 * np.pi * (k - 300) / 600)
                reference = LocomotionReferenceRecord(
                    readings.t, s.p_com + [0.0, y, 0.0], np.zeros(3), np.zeros(3), s.p_zmp,
                    np.array([0.0, 0.0, 0.0, 1.0]), s.feet, (True, True))  # fmt: skip
            expected, d_expected, e_expected = python.step(readings, reference)
            got, d_got, e_got = native.step(readings, reference)
            assert d_got.status == d_expected.status == (0 if reference is not None else 2)
            worst = max(worst, float(np.abs(got.tau_ref - expected.tau_ref).max()))
            np.testing.assert_allclose(got.q_ref, expected.q_ref, atol=1e-9)
            np.testing.assert_allclose(got.v_ref, expected.v_ref, atol=1e-9)
            assert native.last_solution is not None and native.last_solution.command is not None
            np.testing.assert_allclose(e_got.p_com, e_expected.p_com, atol=1e-12)
            np.testing.assert_allclose(d_got.cop_left, d_expected.cop_left, atol=1e-9)
            np.testing.assert_allclose(d_got.zmp_desired, d_expected.zmp_desired, atol=1e-9)
            readings = sim.step(expected)
    finally:
        sim.close()
    assert worst < 1e-6, f"largest torque difference {worst} N m"


def test_without_a_compiler_the_controller_says_so_and_runs_the_python_qp(
    monkeypatch: pytest.MonkeyPatch,
    tmp_path,
    caplog,  # noqa: ANN001
) -> None:
    monkeypatch.setattr(kernel, "compiler", lambda: None)
    monkeypatch.setattr(kernel, "_LIBRARY", None)
    monkeypatch.setattr(kernel, "_TRIED", False)
    monkeypatch.setenv("WALKMAN_NATIVE_DIR", str(tmp_path))
    with caplog.at_level("WARNING"):
        controller = WholeBodyController(WbcConfig())
    assert type(controller.qp) is WbcQP and type(controller.estimator) is BaseStateEstimator
    assert "native WBC kernel unavailable, using the Python QP" in caplog.text
    assert "no C++ compiler" in caplog.text
