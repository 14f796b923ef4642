"""The whole-body QP alone (thesis Eq. 5.5-5.19) on fixed states: constraints, KKT, physics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.wbc.config import WbcQpConfig
from walkman_locomotion.control.wbc.qp import WbcQP, contact_wrench_rows
from walkman_locomotion.control.wbc.tasks import WbcTargets
from walkman_locomotion.exceptions import InfeasibleQP
from walkman_locomotion.model.robot_model import LOCAL, RobotModel
from walkman_msgs_py.records import FootTarget, Pose

G = np.array([0.0, 0.0, -9.81])
TOL = 1e-4


def _setup(
    variant: str, config: WbcQpConfig, seed: int = 0, speed: float = 0.05
) -> tuple[RobotModel, WbcQP, np.ndarray, np.ndarray]:
    robot = RobotModel(wd.load_pinocchio(variant))
    qp = WbcQP(config, robot, (wd.sole_rectangle("left"), wd.sole_rectangle("right")))
    q, _ = wd.standing_configuration(variant)
    rng = np.random.default_rng(seed)
    v = speed * rng.standard_normal(robot.nv)
    robot.update(q, v)
    # feet fixed on the ground: remove the sole velocities from v (least squares on the joints)
    J = np.vstack([robot.jacobian(f, LOCAL) for f in qp.sole_ids])  # noqa: N806
    v -= np.linalg.pinv(J) @ (J @ v)
    robot.update(q, v)
    return robot, qp, q, v


def _targets(
    robot: RobotModel,
    q: np.ndarray,
    contact: tuple[bool, bool] = (True, True),
    a_com: np.ndarray | None = None,
    dp_com: np.ndarray | None = None,
) -> WbcTargets:
    feet = tuple(
        FootTarget(
            Pose(
                robot.placement(f).translation.copy(),
                pin.Quaternion(robot.placement(f).rotation).coeffs().copy(),
            )
        )
        for f in (robot.frame_id("l_sole"), robot.frame_id("r_sole"))
    )
    p = robot.p_com.copy() + (np.zeros(3) if dp_com is None else dp_com)
    return WbcTargets(
        p,
        robot.v_com.copy(),
        np.zeros(3) if a_com is None else a_com,
        np.eye(3),
        feet,  # type: ignore[arg-type]
        contact,
        q[7:].copy(),
    )


def _check_constraints(
    robot: RobotModel, qp: WbcQP, sol, contact: tuple[bool, bool], v: np.ndarray
) -> None:  # noqa: ANN001
    cfg = qp.config
    J = [robot.jacobian(f, LOCAL) for f in qp.sole_ids]  # noqa: N806
    # full equation of motion (5.5), every row: M a + h = S^T tau + sum J_i^T lambda_i
    lhs = robot.M @ sol.a + robot.h
    rhs = np.concatenate((np.zeros(6), sol.tau)) + sum(
        Ji.T @ w for Ji, w in zip(J, sol.wrenches, strict=False)
    )
    np.testing.assert_allclose(lhs, rhs, atol=1e-3 * np.abs(lhs).max())
    assert np.all(np.abs(sol.tau) <= robot.tau_max * cfg.torque_limit_scale + TOL)
    for i, (Ji, w) in enumerate(zip(J, sol.wrenches, strict=False)):
        if not contact[i]:
            np.testing.assert_allclose(w, 0.0, atol=1e-6)
            continue
        np.testing.assert_allclose(
            Ji @ sol.a + robot.drift(qp.sole_ids[i], LOCAL), 0.0, atol=1e-5
        )  # (5.9)
        fx, fy, fz, mx, my, mz = w
        assert fz >= cfg.min_normal_force - TOL
        assert abs(fx) <= cfg.friction * fz + TOL and abs(fy) <= cfg.friction * fz + TOL  # (5.10)
        x0, x1, y0, y1 = qp.rectangles[i]
        assert x0 - TOL <= -my / fz <= x1 + TOL and y0 - TOL <= mx / fz <= y1 + TOL  # (5.11)


@pytest.mark.parametrize("eliminate", [True, False], ids=["null space", "full"])
@pytest.mark.parametrize("variant", ["lower_body", "full_body"])
def test_standing_solution_is_feasible_and_optimal(variant: str, eliminate: bool) -> None:
    robot, qp, q, v = _setup(variant, WbcQpConfig(eliminate_equalities=eliminate))
    sol = qp.solve(q, v, _targets(robot, q, dp_com=np.array([0.02, -0.01, 0.0])))
    _check_constraints(robot, qp, sol, (True, True), v)
    # KKT: stationarity and complementarity with proxsuite's multipliers
    p = qp.problem
    x = np.concatenate((sol.a, sol.wrenches.ravel()))
    y, z = qp.multipliers()
    residual = p["H"] @ x + p["g"] + p["A"].T @ y + p["C"].T @ z
    assert np.abs(residual).max() < 1e-4 * max(1.0, np.abs(p["g"]).max())
    Cx = p["C"] @ x  # noqa: N806
    assert np.all(Cx <= p["u"] + TOL) and np.all(Cx >= p["l"] - TOL)
    assert np.all(np.abs(z[z > 1e-6] * (Cx[z > 1e-6] - p["u"][z > 1e-6])) < 1e-3)
    assert np.all(np.abs(z[z < -1e-6] * (Cx[z < -1e-6] - p["l"][z < -1e-6])) < 1e-3)


def test_pure_com_task_gives_contact_wrench_sum_m_times_com_acceleration_plus_g() -> None:
    """With only the CoM task, sum_i R_i f_i = m (C_ddot + g) (Newton, centroidal dynamics)."""
    config = WbcQpConfig(
        w_angular_momentum=0.0,
        w_base=0.0,
        w_posture=0.0,
        w_upper_body=0.0,
        w_shoulders=0.0,
        w_force=0.0,
        w_torque=0.0,
        w_regularization=1e-9,
    )
    robot, qp, q, _ = _setup("lower_body", config)
    v = np.zeros(robot.nv)
    robot.update(q, v)
    a_com = np.array([0.4, -0.3, 0.5])
    sol = qp.solve(q, v, _targets(robot, q, a_com=a_com))
    total = sum(
        robot.placement(f).rotation @ w[:3] for f, w in zip(qp.sole_ids, sol.wrenches, strict=False)
    )
    np.testing.assert_allclose(total, robot.mass * (a_com - G), rtol=1e-4, atol=1e-3)
    np.testing.assert_allclose(
        robot.A_G[:3] @ sol.a / robot.mass, a_com, atol=1e-4
    )  # v = 0: no drift
    _check_constraints(robot, qp, sol, (True, True), v)


def test_swinging_foot_has_no_wrench_and_tracks_its_task() -> None:
    robot, qp, q, v = _setup("lower_body", WbcQpConfig())
    robot.update(q, v)
    r_sole = robot.frame_id("r_sole")
    targets = _targets(robot, q, contact=(True, False))
    lift = FootTarget(targets.feet[1].pose, np.zeros(6), np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]))
    com_over_left = robot.placement(robot.frame_id("l_sole")).translation
    targets = WbcTargets(
        np.array([com_over_left[0], com_over_left[1] - 0.01, robot.p_com[2]]),
        targets.v_com,
        targets.a_com,
        targets.R_base,
        (targets.feet[0], lift),
        (True, False),
        targets.q_posture,
    )
    sol = qp.solve(q, v, targets)
    _check_constraints(robot, qp, sol, (True, False), v)
    from walkman_locomotion.model.robot_model import WORLD_ALIGNED

    a_foot = robot.jacobian(r_sole, WORLD_ALIGNED) @ sol.a + robot.drift(r_sole, WORLD_ALIGNED)
    assert a_foot[2] > 0.5  # lifts (weighted, not exact: tracks the commanded 1 m/s^2 upwards)
    assert "r_foot" in sol.task_names


def test_no_torque_to_hold_the_robot_raises_infeasible_with_the_problem() -> None:
    robot, qp, q, v = _setup(
        "lower_body", WbcQpConfig(torque_limit_scale=0.01, min_normal_force=2000.0)
    )
    with pytest.raises(InfeasibleQP) as info:
        qp.solve(q, v, _targets(robot, q))
    assert isinstance(info.value.problem, dict) and info.value.problem["H"].shape == (
        qp.n_x,
        qp.n_x,
    )


@pytest.mark.parametrize("eliminate", [True, False], ids=["null space", "full"])
def test_a_failing_qp_stays_short_and_solves_once_a_tick_from_scratch(eliminate: bool) -> None:
    """Iterations capped (max_iterations x max_inner_iterations in all); after a failed tick the
    next one is one cold solve, not a warm one and a cold retry; a cold solve starts from the
    equality-constrained guess (in warm-start mode `init` kept the failed result as its start)."""
    config = WbcQpConfig(
        torque_limit_scale=0.01, min_normal_force=2000.0, eliminate_equalities=eliminate
    )
    robot, qp, q, v = _setup("lower_body", config)
    calls: list[str] = []
    name = "_qp_reduced" if eliminate else "_qp"
    solver = getattr(qp, name)
    init, update = solver.init, solver.update

    class Spy:  # proxsuite's QP object takes no new attributes: wrap it
        settings = solver.settings

        @property
        def results(self):  # noqa: ANN201
            return solver.results

        def init(self, *args):  # noqa: ANN002, ANN201
            calls.append(f"init {solver.settings.initial_guess.name}")
            return init(*args)

        def update(self, *args):  # noqa: ANN002, ANN201
            calls.append("update")
            return update(*args)

        def solve(self):  # noqa: ANN201
            return solver.solve()

    setattr(qp, name, Spy())
    for _ in range(3):
        with pytest.raises(InfeasibleQP):
            qp.solve(q, v, _targets(robot, q))
        assert solver.results.info.iter <= config.max_iterations * config.max_inner_iterations
    cold = "init EQUALITY_CONSTRAINED_INITIAL_GUESS"
    assert calls == [cold, cold, cold]  # the first solve is cold anyway; then one a tick
    ok = WbcQpConfig(eliminate_equalities=eliminate)
    robot, qp, q, v = _setup("lower_body", ok)
    qp.solve(q, v, _targets(robot, q))
    solver = getattr(qp, name)
    assert solver.settings.initial_guess.name == "WARM_START_WITH_PREVIOUS_RESULT"
    qp.solve(q, v, _targets(robot, q))  # warm: solved in far fewer iterations than the cap
    assert solver.results.info.iter < ok.max_iterations


def test_contact_wrench_rows_match_friction_and_cop() -> None:
    rect, mu = (-0.1, 0.2, -0.05, 0.07), 0.5
    G_ = contact_wrench_rows(rect, mu)  # noqa: N806
    fz = 100.0

    def wrench(fx: float, fy: float, px: float, py: float) -> np.ndarray:
        return np.array(
            [fx, fy, fz, py * fz, -px * fz, 0.0]
        )  # m = p x f for f = (., ., fz) at (px, py, 0)

    inside = [wrench(mu * fz, -mu * fz, px, py) for px in rect[:2] for py in rect[2:]]
    assert all(np.all(G_[:10] @ w <= 1e-9) for w in inside)
    for w in (
        wrench(1.01 * mu * fz, 0, 0, 0),
        wrench(0, 0, 0.21, 0),
        wrench(0, 0, -0.11, 0),
        wrench(0, 0, 0, 0.08),
        wrench(0, 0, 0, -0.06),
    ):
        assert np.any(G_[:10] @ w > 1e-9)
    assert G_[10] @ wrench(0, 0, 0, 0) == fz


def test_proxsuite_agrees_with_another_solver() -> None:
    qpsolvers = pytest.importorskip("qpsolvers")
    if "daqp" not in qpsolvers.available_solvers:
        pytest.skip("daqp not installed")
    robot, qp, q, v = _setup("lower_body", WbcQpConfig(), seed=5)
    sol = qp.solve(q, v, _targets(robot, q, dp_com=np.array([0.0, 0.03, 0.0])))
    p = qp.problem
    up, lo = p["u"] < 1e19, p["l"] > -1e19
    x = qpsolvers.solve_qp(
        p["H"],
        p["g"],
        np.vstack((p["C"][up], -p["C"][lo])),
        np.concatenate((p["u"][up], -p["l"][lo])),
        p["A"],
        p["b"],
        solver="daqp",
    )
    x_prox = np.concatenate((sol.a, sol.wrenches.ravel()))

    def cost(x: np.ndarray) -> float:
        return float(0.5 * x @ p["H"] @ x + p["g"] @ x)

    assert cost(x_prox) == pytest.approx(cost(x), rel=1e-5, abs=1e-6)


def test_wrenches_stay_inside_the_friction_cone_not_just_the_pyramid() -> None:
    """(5.10) is inscribed in the cone of mu_qp = margin x mu: |f_t| <= mu_qp f_z in every
    direction, also along the pyramid's diagonals where the thesis' pyramid allows sqrt(2) mu."""
    config = WbcQpConfig(friction=0.1)  # low: friction binds before the CoP bounds do
    robot, qp, q, v = _setup("lower_body", config)
    a_com = np.array([1.5, 1.5, 0.0])  # diagonal and beyond what friction allows
    for _ in range(3):
        sol = qp.solve(q, v, _targets(robot, q, a_com=a_com))
    mu_qp = config.friction_margin * config.friction
    for w in sol.wrenches:
        assert np.hypot(w[0], w[1]) <= mu_qp * w[2] + TOL
    assert max(np.hypot(w[0], w[1]) / w[2] for w in sol.wrenches) > 0.95 * mu_qp  # at the cone
    assert config.friction_pyramid == pytest.approx(mu_qp / np.sqrt(2.0))


def test_tangential_force_is_split_in_proportion_to_the_normal_forces() -> None:
    """(5.18): under a sideways CoM acceleration with one foot nearly unloaded, both feet use the
    same fraction of their friction cone (the shares lag one solve)."""
    robot, qp, q, v = _setup("lower_body", WbcQpConfig(min_normal_force=50.0))
    l_sole = robot.placement(robot.frame_id("l_sole")).translation
    dp = np.array([0.0, 0.8 * (l_sole[1] - robot.p_com[1]), 0.0])  # CoM towards the left foot
    for _ in range(3):
        sol = qp.solve(q, v, _targets(robot, q, a_com=np.array([0.0, -1.5, 0.0]), dp_com=dp))
    ratios = [np.hypot(w[0], w[1]) / w[2] for w in sol.wrenches]
    f_z = sol.wrenches[:, 2]
    assert f_z.max() > 2.0 * f_z.min()  # really uneven
    assert ratios[0] == pytest.approx(ratios[1], rel=0.05, abs=0.005)
    total = np.hypot(*sol.wrenches[:, :2].sum(axis=0)) / f_z.sum()
    assert max(ratios) <= 1.1 * total  # nobody uses more than the whole robot's friction share


def test_friction_margin_is_validated() -> None:
    from walkman_locomotion.exceptions import ConfigError

    for bad in (0.0, 1.2, float("nan")):
        with pytest.raises(ConfigError, match="friction_margin"):
            WbcQpConfig(friction_margin=bad)


@pytest.mark.parametrize("variant", ["lower_body", "full_body"])
def test_each_solve_starts_from_the_last_solution(variant: str) -> None:
    """Warm start from the last solution: the same state solved again starts at the previous x
    and stops there (0 iterations, the same solution); the next tick (one 1 ms step on) takes a
    few iterations, no more than a fresh solver from the equality-constrained guess, and both
    land on the same optimum."""
    robot, qp, q, v = _setup(variant, WbcQpConfig())
    targets = _targets(robot, q)
    first = qp.solve(q, v, targets)
    again = qp.solve(q, v, targets)
    assert first.iterations >= 1
    assert again.iterations == 0
    np.testing.assert_array_equal(again.a, first.a)
    np.testing.assert_array_equal(again.wrenches, first.wrenches)
    dt = 1e-3
    q1, v1 = pin.integrate(robot.model, q, v * dt), v + again.a * dt
    robot.update(q1, v1)
    warm = qp.solve(q1, v1, targets)
    fresh_robot, fresh, _, _ = _setup(variant, WbcQpConfig())
    fresh_robot.update(q1, v1)
    fresh._ctx.wrenches = again.wrenches  # the force task's shares, as in the warm solver
    cold = fresh.solve(q1, v1, targets)
    assert warm.iterations <= min(3, cold.iterations)
    scale = np.abs(cold.wrenches).max()
    np.testing.assert_allclose(warm.wrenches, cold.wrenches, atol=1e-3 * scale)
    np.testing.assert_allclose(warm.a, cold.a, atol=1e-3 * np.abs(cold.a).max())


def test_joint_limit_rows_stop_a_knee_short_of_its_limit() -> None:
    """A swinging knee driven past straight (posture target -0.5 rad) at -2 rad/s, 0.07 rad from
    its margin: without limit rows the QP brakes it too little; with them it brakes, at
    q_ddot >= (-sqrt(2 B d) - v) / D (B braking, d distance to the margin), capped at B; every
    bound holds; a knee at rest inside its margin is held (q_ddot >= 0), not pushed back."""
    weights = dict(w_posture=1.0, posture_kp=100.0, posture_kd=20.0)
    limited = WbcQpConfig(
        joint_limit_horizon=0.02, joint_limit_margin=0.05, joint_limit_braking=20.0, **weights
    )
    results = {}
    for name, config in (("free", WbcQpConfig(**weights)), ("limited", limited)):
        robot, qp, q, v = _setup("lower_body", config, speed=0.0)
        k = robot.joint_names.index("RKneeSag")
        q[7 + k], v[6 + k] = 0.12, -2.0
        robot.update(q, v)
        targets = _targets(robot, q, contact=(True, False))
        posture = targets.q_posture.copy()
        posture[k] = -0.5
        targets = dataclasses.replace(targets, q_posture=posture)
        sol = qp.solve(q, v, targets)
        results[name] = sol.a[6 + k]
        if name == "limited":
            D, B = 0.02, 20.0  # noqa: N806
            to_min = np.maximum(q[7:] - (robot.q_min + 0.05), 0.0)
            to_max = np.maximum(robot.q_max - 0.05 - q[7:], 0.0)
            lower = np.minimum((-np.sqrt(2 * B * to_min) - v[6:]) / D, B)
            upper = np.maximum((np.sqrt(2 * B * to_max) - v[6:]) / D, -B)
            assert np.all(sol.a[6:] >= lower - 1e-4) and np.all(sol.a[6:] <= upper + 1e-4)
            assert qp.n_in == robot.nj + 22 + robot.nj
            q[7 + k], v[6 + k] = 0.02, 0.0  # at rest inside the margin: held, not pushed back
            robot.update(q, v)
            held = qp.solve(q, v, targets).a[6 + k]
            assert -1e-6 <= held < 1.0
    # 2 rad/s is faster than the 1.67 rad/s that stops in 0.07 rad at 20 rad/s^2: braking
    needed = (2.0 - np.sqrt(2 * 20.0 * 0.07)) / 0.02
    assert results["free"] < needed - 1.0 < results["limited"] + 1e-4 - 1.0


def test_per_joint_torque_weights_and_lateral_com_weight() -> None:
    """A high torque weight on the ankle rolls shrinks their torque; w_com_y = 0 leaves a lateral
    CoM error alone while the sagittal one is still corrected; bad lists are rejected."""
    from walkman_locomotion.exceptions import ConfigError

    dp = np.array([0.02, 0.02, 0.0])  # [m] CoM target offset, sagittal and lateral
    solutions = {}
    for name, config in (
        ("default", WbcQpConfig()),
        (
            "ankles",
            WbcQpConfig(torque_weight_joints=("LAnkLat", "RAnkLat"), torque_weights=(10.0, 10.0)),
        ),
        ("no_lateral", WbcQpConfig(w_com_y=0.0)),
    ):
        robot, qp, q, v = _setup("lower_body", config, speed=0.0)
        solutions[name] = (robot, qp.solve(q, v, _targets(robot, q, dp_com=dp)))
    robot, default = solutions["default"]
    ankles = [robot.joint_names.index(n) for n in ("LAnkLat", "RAnkLat")]
    weighted = solutions["ankles"][1].tau[ankles]
    assert np.abs(weighted).max() < 0.5 * np.abs(default.tau[ankles]).max()
    com_acc = {k: robot.A_G[:3] @ s.a / robot.mass for k, (robot, s) in solutions.items()}
    assert com_acc["default"][1] > 0.3  # towards the lateral target (kp 40 x 2 cm = 0.8)
    assert abs(com_acc["no_lateral"][1]) < 0.1 * com_acc["default"][1]
    assert com_acc["no_lateral"][0] == pytest.approx(com_acc["default"][0], rel=0.2)
    with pytest.raises(ConfigError, match="as many"):
        WbcQpConfig(torque_weight_joints=("LAnkLat",), torque_weights=())
    robot = RobotModel(wd.load_pinocchio("lower_body"))
    with pytest.raises(ConfigError, match="not joints"):
        WbcQP(
            WbcQpConfig(torque_weight_joints=("Elbow",), torque_weights=(1.0,)),
            robot,
            (wd.sole_rectangle("left"), wd.sole_rectangle("right")),
        )


def _solve_sequence(config: WbcQpConfig) -> tuple[WbcQP, list[np.ndarray]]:
    """X of each tick of a double, single, single (other foot), double support sequence."""
    robot, qp, q, v = _setup("lower_body", config, seed=7)
    solutions = []
    for contact in [(True, True), (True, False), (False, True), (True, True)]:
        robot.update(q, v)
        sol = qp.solve(q, v, _targets(robot, q, contact, dp_com=np.array([0.01, -0.02, 0.0])))
        solutions.append(np.concatenate((sol.a, sol.wrenches.ravel())))
    return qp, solutions


def test_the_null_space_qp_and_the_full_qp_have_the_same_solution() -> None:
    """Solved tightly, both forms agree on every contact set (the same problem)."""
    tight = {"eps_abs": 1e-10, "max_iterations": 1000, "max_inner_iterations": 1000}
    reduced, xs = _solve_sequence(WbcQpConfig(**tight))
    full, xs_full = _solve_sequence(WbcQpConfig(**tight, eliminate_equalities=False))
    assert reduced._eliminated and not full._eliminated
    for x, x_full in zip(xs, xs_full, strict=True):
        np.testing.assert_allclose(x, x_full, atol=1e-6 * max(1.0, np.abs(x_full).max()))


def test_rank_deficient_equalities_are_solved_by_the_full_qp(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from walkman_locomotion.control.wbc import equality_elimination

    _, xs_full = _solve_sequence(WbcQpConfig(eliminate_equalities=False))
    monkeypatch.setattr(equality_elimination, "RANK_TOLERANCE", 1.0)  # every A deficient
    qp, xs = _solve_sequence(WbcQpConfig())
    assert not qp._eliminated
    for x, x_full in zip(xs, xs_full, strict=True):
        np.testing.assert_allclose(x, x_full, atol=1e-12 * max(1.0, np.abs(x_full).max()))
