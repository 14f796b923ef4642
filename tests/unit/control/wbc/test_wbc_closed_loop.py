"""WholeBodyController in closed loop with MujocoSimulator, in-process (no ROS): thesis §5.3.

Standing, CoM sway, pushes on the pelvis, and the full-body balance with arms of §5.3.2. Every run
also checks the contact physics on the simulator's side: each foot's CoP (from its F/T sensor)
inside its sole, tangential forces within the floor's friction (mu = 1) and the QP's own wrenches
within the QP's pyramid, applied joint torques within the limits, no foot lifting or slipping.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import walkman_description as wd
from walkman_locomotion.control.wbc.config import WbcConfig, WbcQpConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_msgs_py.records import (
    INPUT_REJECTED,
    NO_REFERENCE,
    OK,
    QP_FAILED,
    ImuRecord,
    JointStateRecord,
    LocomotionReferenceRecord,
    SensorReadings,
)
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.perturbations import Disturbance
from walkman_sim_bridge.simulator import MujocoSimulator

pytestmark = pytest.mark.slow
SETTLE = 2.0  # [s] stance hold (CoM moved over the feet centre) before the test proper
SIM_FRICTION = 1.0  # SimConfig default


@dataclass
class Run:
    """What a closed-loop run measured (after SETTLE unless noted)."""

    t: list[float] = field(default_factory=list)
    com_true: list[np.ndarray] = field(default_factory=list)  # MuJoCo CoM, in odom
    com_ref: list[np.ndarray] = field(default_factory=list)
    base_z: list[float] = field(default_factory=list)
    statuses: set[int] = field(default_factory=set)
    sole_motion: float = 0.0  # [m] max displacement of a sole site since SETTLE
    min_fz: float = np.inf  # [N] smallest measured normal force of a foot
    friction_ratio: float = 0.0  # max |f_t| / f_z measured (f_z > 50 N)
    qp_friction_ratio: float = 0.0  # max |f_x|, |f_y| / f_z of the QP's wrenches
    cop_outside: float = 0.0  # [m] worst distance of a measured CoP outside its sole rectangle
    desired_cop_outside: float = 0.0  # [m] the same for the diagnostics' desired CoP (the QP's)
    desired_zmp_gap: float = 0.0  # [m] |desired ZMP - f_z-weighted mean of the desired CoPs|
    torque_ratio: float = 0.0  # max |tau_commanded| / tau_max, before the driver's clipping
    shoulder_excursion: float = 0.0  # [rad] max |q - q(SETTLE)| over the shoulder joints
    upper_excursion: float = (
        0.0  # [rad] the same over the other upper-body joints (waist, neck, ...)
    )

    def rms(self) -> float:
        """RMS distance between the true CoM and the reference [m]."""
        e = np.asarray(self.com_true) - np.asarray(self.com_ref)
        return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))


def _sole_ft(model: pin.Model, side: str) -> np.ndarray:
    """6x6 map of an F/T wrench [f; m] (sensor frame, origin) to the sole frame and origin."""
    s, f = (
        model.frames[model.getFrameId(f"{side}_sole")],
        model.frames[model.getFrameId(f"{side}_foot_ft")],
    )
    T = s.placement.inverse() * f.placement  # noqa: N806
    return T.toDualActionMatrix()


def run_closed_loop(
    variant: str,
    duration: float,
    reference: Callable[[float, WholeBodyController], LocomotionReferenceRecord | None]
    | None = None,
    disturbances: tuple[Disturbance, ...] = (),
    config: WbcConfig | None = None,
) -> Run:
    """SETTLE s holding the stance, then `duration` s with the reference (t from SETTLE)."""
    sim = MujocoSimulator(
        SimConfig(variant=variant, publish_ground_truth=True, disturbances=disturbances)
    )
    wbc = WholeBodyController(config or WbcConfig(variant=variant))
    model = wbc.robot.model
    X = {0: _sole_ft(model, "l"), 1: _sole_ft(model, "r")}  # noqa: N806
    rects = (wd.sole_rectangle("left"), wd.sole_rectangle("right"))
    shoulders = [i for i, n in enumerate(sim.joint_names) if n.startswith(("LSh", "RSh"))]
    upper = [
        i for i, n in enumerate(sim.joint_names) if n.startswith(("Waist", "Neck", "LElb", "RElb"))
    ]
    sites = [
        mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_SITE, s) for s in ("l_sole", "r_sole")
    ]
    readings = sim.reset()
    out, offset, soles0, q_sh0, q_up0 = Run(), None, None, None, None
    for _ in range(int(round((SETTLE + duration) * 1000))):
        t = readings.t - SETTLE
        ref = reference(t, wbc) if (reference is not None and t >= 0.0) else None
        command, diag, estimate = wbc.step(readings, ref)
        assert np.all(np.isfinite(command.tau_ref)) and np.all(np.isfinite(command.q_ref))
        truth = readings.ground_truth
        assert truth is not None
        if offset is None:
            offset = estimate.base.position - truth.p_world_base
        if t >= 0.0:
            if soles0 is None:
                soles0 = [sim.data.site_xpos[s].copy() for s in sites]
                q_sh0 = readings.joints.q[shoulders].copy()
                q_up0 = readings.joints.q[upper].copy()
            out.t.append(t)
            out.com_true.append(sim.data.subtree_com[0] + offset)
            out.com_ref.append(diag.com_desired.copy())
            out.base_z.append(float(truth.p_world_base[2]))
            out.statuses.add(diag.status)
            for side, ft in ((0, readings.ft_left), (1, readings.ft_right)):
                w = X[side] @ np.concatenate((ft.force, ft.torque))
                out.min_fz = min(out.min_fz, w[2])
                if w[2] > 50.0:
                    out.friction_ratio = max(out.friction_ratio, np.hypot(w[0], w[1]) / w[2])
                    x0, x1, y0, y1 = rects[side]
                    px, py = -w[4] / w[2], w[3] / w[2]
                    out.cop_outside = max(out.cop_outside, x0 - px, px - x1, y0 - py, py - y1)
            if wbc.last_solution is not None and diag.status != QP_FAILED:
                fz = [float(w[2]) for w in wbc.last_solution.wrenches]
                cops = (diag.cop_left_desired, diag.cop_right_desired)
                mean = (fz[0] * cops[0] + fz[1] * cops[1]) / sum(fz)  # flat ground: = the ZMP
                out.desired_zmp_gap = max(
                    out.desired_zmp_gap, float(np.linalg.norm(mean[:2] - diag.zmp_desired[:2]))
                )
                for side, cop in enumerate(cops):
                    if fz[side] > 50.0:  # in the sole's frame (odom -> world -> sole)
                        R = sim.data.site_xmat[sites[side]].reshape(3, 3)  # noqa: N806
                        px, py, _ = R.T @ (cop - offset - sim.data.site_xpos[sites[side]])
                        x0, x1, y0, y1 = rects[side]
                        out.desired_cop_outside = max(
                            out.desired_cop_outside, x0 - px, px - x1, y0 - py, py - y1
                        )
                for w in wbc.last_solution.wrenches:
                    if w[2] > 1.0:
                        out.qp_friction_ratio = max(
                            out.qp_friction_ratio, abs(w[0]) / w[2], abs(w[1]) / w[2]
                        )
            j = readings.joints  # App. A law on the state the command answers (same joint order)
            tau = (
                command.tau_ref
                + command.kp * (command.q_ref - j.q)
                + command.kd * (command.v_ref - j.v)
            )
            out.torque_ratio = max(out.torque_ratio, float(np.max(np.abs(tau) / sim.effort_limit)))
            out.sole_motion = max(
                out.sole_motion,
                *(
                    float(np.linalg.norm(sim.data.site_xpos[s] - p0))
                    for s, p0 in zip(sites, soles0, strict=True)
                ),
            )
            if shoulders:
                out.shoulder_excursion = max(
                    out.shoulder_excursion,
                    float(np.max(np.abs(readings.joints.q[shoulders] - q_sh0))),
                )
                out.upper_excursion = max(
                    out.upper_excursion, float(np.max(np.abs(readings.joints.q[upper] - q_up0)))
                )
        readings = sim.step(command)
    return out


def sway(
    amplitude: np.ndarray, frequency: float, ramp: float = 1.0
) -> Callable[[float, WholeBodyController], LocomotionReferenceRecord]:
    """CoM reference c0 + A r(t) sin(w t) about the stance, r ramping linearly to 1 in `ramp` s."""
    w = 2.0 * np.pi * frequency

    def reference(t: float, wbc: WholeBodyController) -> LocomotionReferenceRecord:
        assert wbc.stance is not None
        stance = wbc.stance.targets
        r, dr = (t / ramp, 1.0 / ramp) if t < ramp else (1.0, 0.0)
        s, c = np.sin(w * t), np.cos(w * t)
        return LocomotionReferenceRecord(
            SETTLE + t,
            stance.p_com + amplitude * r * s,
            amplitude * (dr * s + r * w * c),
            amplitude * (2 * dr * w * c - r * w * w * s),
            stance.p_zmp,
            np.array([0.0, 0.0, 0.0, 1.0]),
            stance.feet,
            (True, True),
        )

    return reference


def hold(t: float, wbc: WholeBodyController) -> LocomotionReferenceRecord:
    """The stance as an explicit reference."""
    assert wbc.stance is not None
    s = wbc.stance.targets
    return LocomotionReferenceRecord(
        SETTLE + t,
        s.p_com,
        s.v_com,
        s.a_com,
        s.p_zmp,
        np.array([0.0, 0.0, 0.0, 1.0]),
        s.feet,
        (True, True),
    )


def _assert_contact_physics(run: Run, config: WbcQpConfig, z0: float) -> None:
    assert min(run.base_z) > z0 - 0.05, "fell (pelvis dropped more than 5 cm)"
    assert run.statuses <= {OK, NO_REFERENCE}, f"statuses {run.statuses}"
    assert run.min_fz > 10.0, f"a foot lifted: min normal force {run.min_fz:.1f} N"
    assert run.sole_motion < 0.005, f"a foot slipped or tilted: {run.sole_motion * 1e3:.1f} mm"
    assert run.cop_outside < 1e-3, f"a measured CoP left its sole by {run.cop_outside * 1e3:.1f} mm"
    assert run.desired_cop_outside < 1e-3, (  # (5.11) on the QP's wrenches, as diagnosed
        f"a desired CoP left its sole by {run.desired_cop_outside * 1e3:.1f} mm"
    )
    # equal only on one plane: the soles' estimated heights differ by a fraction of a mm, and the
    # QP's tangential forces then move the ZMP by f_t / f_z x that (measured 3e-5 m under a push)
    assert run.desired_zmp_gap < 1e-4, f"desired ZMP vs CoPs: {run.desired_zmp_gap:.2e} m"
    assert run.friction_ratio < SIM_FRICTION, f"measured |f_t|/f_z = {run.friction_ratio:.2f}"
    assert run.qp_friction_ratio <= config.friction + 1e-4, (
        f"QP |f_t|/f_z = {run.qp_friction_ratio:.3f}"
    )
    assert run.torque_ratio <= 1.0, f"commanded torque {run.torque_ratio:.3f} x the limit"


def test_stands_10_s() -> None:
    run = run_closed_loop("lower_body", 10.0)
    _assert_contact_physics(run, WbcQpConfig(), run.base_z[0])
    com = np.asarray(run.com_true)
    assert np.max(np.linalg.norm(com[:, :2] - com[0, :2], axis=1)) < 0.005  # CoM drift [m]
    assert max(run.base_z) - min(run.base_z) < 0.01


def test_com_sway_5_cm_at_0p5_hz_tracks_within_1_cm_rms() -> None:
    run = run_closed_loop("lower_body", 6.0, reference=sway(np.array([0.0, 0.05, 0.0]), 0.5))
    _assert_contact_physics(run, WbcQpConfig(), run.base_z[0])
    rms = run.rms()
    print(f"CoM sway 5 cm 0.5 Hz: tracking RMS {rms * 1e3:.2f} mm")
    assert rms < 0.01
    swing = np.ptp(np.asarray(run.com_true)[:, 1])
    assert swing > 0.09  # it really swayed +-5 cm


@pytest.mark.parametrize(
    "direction", [(1.0, 0.0), (0.0, 1.0)], ids=["from_behind", "from_the_side"]
)
def test_withstands_150_N_for_0p2_s_on_the_pelvis(direction: tuple[float, float]) -> None:
    push = Disturbance(
        t=SETTLE + 0.5,
        duration=0.2,
        body="base_link",
        force=(150.0 * direction[0], 150.0 * direction[1], 0.0),
    )
    run = run_closed_loop("lower_body", 3.0, reference=hold, disturbances=(push,))
    _assert_contact_physics(run, WbcQpConfig(), run.base_z[0])
    com = np.asarray(run.com_true)
    deviation = np.max(np.linalg.norm(com[:, :2] - com[0, :2], axis=1))
    print(
        f"push {direction}: peak CoM deviation {deviation * 1e3:.1f} mm, "
        f"min f_z {run.min_fz:.0f} N, "
        f"friction {run.friction_ratio:.2f}, feet moved {run.sole_motion * 1e3:.2f} mm"
    )
    assert deviation > 0.005  # the push was felt
    assert np.linalg.norm(com[-1, :2] - com[0, :2]) < 0.01  # and recovered within 2.3 s


def test_full_body_balances_with_its_arms_when_pushed_from_behind() -> None:
    """§5.3.2: CoM task highest, upper body held in joint space except low-weight shoulders, pelvis
    upright, centroidal angular momentum damped to zero, forces distributed by foot-CoM distance."""
    push = Disturbance(t=SETTLE + 0.5, duration=0.2, body="base_link", force=(150.0, 0.0, 0.0))
    config = WbcConfig(variant="full_body")
    run = run_closed_loop("full_body", 3.0, reference=hold, disturbances=(push,), config=config)
    _assert_contact_physics(run, config.qp, run.base_z[0])
    print(
        f"full body push from behind: peak shoulder excursion {run.shoulder_excursion:.3f} rad, "
        f"other upper-body joints {run.upper_excursion:.3f} rad"
    )
    assert run.shoulder_excursion > 0.05  # the arms take part
    assert run.upper_excursion < run.shoulder_excursion / 2  # the rest of the upper body is held
    com = np.asarray(run.com_true)
    assert np.linalg.norm(com[-1, :2] - com[0, :2]) < 0.01


# -- failures never reach the robot as NaN ------------------------------------------------------


def test_bad_input_and_qp_failure_give_safe_commands(monkeypatch: pytest.MonkeyPatch) -> None:
    from walkman_locomotion.exceptions import InfeasibleQP

    sim = MujocoSimulator(SimConfig(variant="lower_body"))
    wbc = WholeBodyController(WbcConfig(variant="lower_body"))
    readings = sim.reset()
    command, diag, _ = wbc.step(readings, None)
    assert diag.status == NO_REFERENCE
    readings = sim.step(command)
    # a NaN encoder: input rejected, hold the last feed-forward around the measured posture
    q = readings.joints.q.copy()
    q[3] = np.nan
    bad = SensorReadings(
        readings.t,
        JointStateRecord(
            readings.t, readings.joints.names, q, readings.joints.v, readings.joints.tau
        ),
        ImuRecord(readings.t, readings.imu.quat_world_imu, readings.imu.omega_imu),
        readings.ft_left,
        readings.ft_right,
    )
    command, diag, _ = wbc.step(bad, None)
    assert diag.status == INPUT_REJECTED and "non-finite" in diag.message
    assert all(
        np.all(np.isfinite(a))
        for a in (command.q_ref, command.v_ref, command.tau_ref, command.kp, command.kd)
    )
    # a non-finite reference is dropped
    ref = hold(0.0, wbc)
    ref = LocomotionReferenceRecord(
        ref.t,
        ref.p_com * np.nan,
        ref.v_com,
        ref.a_com,
        ref.p_zmp,
        ref.quat_base,
        ref.feet,
        ref.contact,
    )
    command, diag, _ = wbc.step(readings, ref)
    assert diag.status == INPUT_REJECTED and np.all(np.isfinite(command.tau_ref))

    # the QP fails: hold, then damping after `fallback_ticks`
    def fail(*args: object) -> None:
        raise InfeasibleQP("forced", problem=None)

    monkeypatch.setattr(wbc.qp, "solve", fail)
    statuses, damping = [], []
    for _ in range(wbc.config.joint.fallback_ticks + 2):
        command, diag, _ = wbc.step(readings, None)
        statuses.append(diag.status)
        damping.append(bool(np.all(command.kp == 0.0) and np.all(command.tau_ref == 0.0)))
        assert np.all(np.isfinite(command.tau_ref))
    assert set(statuses) == {QP_FAILED}
    assert not damping[0] and damping[-1]


def test_a_reference_record_reused_across_ticks_gives_the_same_commands() -> None:
    """The controller skips re-checking a reference record it saw last tick (planners publish
    slower than 1 kHz): the commands equal those for a fresh copy of the record every tick.

    Equal to rounding, not bitwise: two proxsuite instances given the same calls differ in the
    last bits (their results depend on where their workspaces sit in memory; two solvers of one
    random QP differed by 4e-11 here), which warm starts carry on.
    """
    sim = MujocoSimulator(SimConfig(variant="lower_body"))
    reused, fresh = WholeBodyController(WbcConfig()), WholeBodyController(WbcConfig())
    readings = sim.reset()
    reused.step(readings, None)
    fresh.step(readings, None)
    ref = hold(0.0, reused)
    for _ in range(300):
        copy = LocomotionReferenceRecord(
            ref.t,
            ref.p_com.copy(),
            ref.v_com.copy(),
            ref.a_com.copy(),
            ref.p_zmp,
            ref.quat_base.copy(),
            ref.feet,
            ref.contact,
        )
        a, diag, _ = reused.step(readings, ref)
        b, _, _ = fresh.step(readings, copy)
        assert diag.status == OK
        np.testing.assert_allclose(a.tau_ref, b.tau_ref, rtol=0.0, atol=1e-9)  # [N m]
        np.testing.assert_allclose(a.q_ref, b.q_ref, rtol=0.0, atol=1e-12)  # [rad]
        readings = sim.step(a)
