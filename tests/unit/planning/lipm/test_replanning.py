"""Re-planning (§3.2.4, eq. 3.10-3.11): reshaping, event trigger, quintic join from measurement."""

import numpy as np
import pytest

from walkman_locomotion.exceptions import ConfigError, InfeasibleQP
from walkman_locomotion.planning.footsteps.contact_schedule import ContactSchedule, FootPose
from walkman_locomotion.planning.footsteps.velocity import FootstepConfig, FootstepGenerator
from walkman_locomotion.planning.lipm.mpc import LipmMpc, LipmMpcConfig
from walkman_locomotion.planning.lipm.replanning import (
    Replanner,
    ReplanningConfig,
    deadband_triggered,
    tanh_reshape,
)
from walkman_locomotion.planning.polynomials import evaluate, quintic
from walkman_msgs_py.records import RIGHT

LEFT0 = FootPose(np.array([0.0, 0.175, 0.0]), 0.0)
RIGHT0 = FootPose(np.array([0.0, -0.175, 0.0]), 0.0)
FOOT = FootstepConfig(n_steps=10)


def walk() -> ContactSchedule:
    steps = FootstepGenerator(FOOT).generate((0.3, 0.0, 0.0), RIGHT, LEFT0, RIGHT0, first_step=True)
    return ContactSchedule.from_footsteps(0.0, LEFT0, RIGHT0, steps)


def replanner(strategy: str = "event", **kw) -> Replanner:
    return Replanner(ReplanningConfig(strategy=strategy, **kw), LipmMpc(LipmMpcConfig()))


def run(r: Replanner, schedule, t_end, dt=0.01, disturb=None):
    """Measured = desired (perfect tracking) except for `disturb(t, state)`."""
    refs, x = [], np.zeros((3, 2))
    for k in range(int(round(t_end / dt)) + 1):
        t = k * dt
        if disturb is not None:
            x = disturb(t, x)
        ref = r.step(x, t, schedule)
        refs.append(ref)
        x = np.stack([ref.position, ref.velocity, ref.acceleration])
    return refs


def test_tanh_reshaping_is_a_soft_deadband():
    k = 60.0  # [1/m], 0.6 per cm as in Fig. 3-6
    e = np.array([-0.05, -0.005, 0.0, 0.005, 0.05])
    out = tanh_reshape(e, k)
    np.testing.assert_allclose(out, -tanh_reshape(-e, k))  # odd
    assert abs(out[3]) < 0.3 * e[3]  # small errors shrink (about k e |e|)
    assert out[3] == pytest.approx(np.tanh(k * 0.005) * 0.005)
    assert out[4] == pytest.approx(e[4], rel=0.01)  # large errors pass through
    assert np.all(np.abs(out) <= np.abs(e))


def test_deadband_fires_only_past_either_threshold():
    th = (0.02, 0.02)
    assert not deadband_triggered(np.array([0.019, -0.019]), th)
    assert deadband_triggered(np.array([0.021, 0.0]), th)
    assert deadband_triggered(np.array([0.0, -0.021]), th)


def test_quintic_matches_both_ends():
    a, b = (
        np.array([[0.1, -0.2], [0.3, 0.0], [-1.0, 2.0]]),
        np.array([[0.2, -0.1], [0.2, 0.1], [0.5, -0.5]]),
    )
    c = quintic(a, b, 0.1)
    np.testing.assert_allclose(evaluate(c, 0.0), a, atol=1e-12)
    np.testing.assert_allclose(evaluate(c, 0.1), b, atol=1e-10)


def test_event_strategy_ignores_errors_inside_the_deadband():
    schedule = walk()
    r = replanner()
    run(r, schedule, 1.0)
    desired = r.desired(1.005)
    small = desired.copy()
    small[0] += [0.015, -0.015]
    ref = r.step(small, 1.005, schedule)
    assert not ref.triggered and not ref.replanned
    np.testing.assert_allclose(ref.position, desired[0])  # the reference does not follow


def test_event_strategy_replans_from_the_measured_state_past_the_threshold():
    schedule = walk()
    r = replanner()
    run(r, schedule, 1.0)
    measured = r.desired(1.005)
    measured[0, 1] += 0.03
    measured[1, 1] += 0.2
    ref = r.step(measured, 1.005, schedule)
    assert ref.triggered and ref.replanned
    np.testing.assert_allclose(ref.plan.knot_state(0), measured)
    # the join starts at the measured state and ends on the next knot, continuously
    np.testing.assert_allclose(
        np.stack([ref.position, ref.velocity, ref.acceleration]), measured, atol=1e-12
    )
    plan = ref.plan
    np.testing.assert_allclose(r.desired(plan.t[1] - 1e-9), plan.knot_state(1), atol=1e-6)
    np.testing.assert_allclose(r.desired(plan.t[1]), plan.knot_state(1), atol=1e-12)
    # and it is then the MPC's own cubic: the state the MPC was given is the state joined
    np.testing.assert_allclose(r.desired(plan.t[0] + 0.05), _cubic(plan, 0.05), atol=1e-9)


def test_constant_rate_reshapes_the_mpc_input_but_joins_the_measured_state():
    schedule = walk()
    r = replanner("constant_rate", tanh_gain=60.0)
    run(r, schedule, 1.0)
    t = 1.1  # a re-planning instant (every 0.1 s)
    desired = r.desired(t)
    measured = desired.copy()
    measured[0] += [0.01, -0.03]
    ref = r.step(measured, t, schedule)
    assert ref.replanned
    np.testing.assert_allclose(
        ref.plan.com_position[0], desired[0] + tanh_reshape(measured[0] - desired[0], 60.0)
    )
    np.testing.assert_allclose(ref.plan.com_velocity[0], desired[1])
    np.testing.assert_allclose(
        ref.position, measured[0], atol=1e-12
    )  # quintic from the measured state
    np.testing.assert_allclose(r.desired(ref.plan.t[1]), ref.plan.knot_state(1), atol=1e-10)


def test_receding_horizon_without_feedback_is_smooth():
    """Inside the deadband, re-planning from the desired state keeps the reference C2-continuous."""
    refs = run(replanner(), walk(), 4.0, dt=0.005)
    acc = np.array([r.acceleration for r in refs])
    assert sum(r.replanned for r in refs) == 41  # every knot
    jerk = max(np.abs(r.plan.jerk[0]).max() for r in refs)
    # |Δc̈| over a tick is at most |jerk| dt: no jump at the re-planning instants
    assert np.max(np.abs(np.diff(acc, axis=0))) <= jerk * 0.005 * (1 + 1e-6)


def test_a_plan_kept_past_its_horizon_holds_its_last_knot_at_rest(monkeypatch):
    """MPC failing for longer than its horizon: the kept plan's end is held, not extrapolated."""
    schedule = walk()
    r = replanner()
    run(r, schedule, 1.0)
    plan = r.plan

    def fail(*args, **kwargs):
        raise InfeasibleQP("solver failure (test)")

    monkeypatch.setattr(r.mpc, "step", fail)
    pushed = r.desired(1.01)
    pushed[0] += 0.05  # past the deadband: re-plans (and fails) every call
    t_end = float(plan.t[-1])
    for t in np.arange(1.01, t_end + 1.0, 0.01):
        ref = r.step(pushed, float(t), schedule)
        assert not ref.replanned and ref.plan is plan
        if t >= t_end:
            np.testing.assert_allclose(ref.position, plan.com_position[-1])
            np.testing.assert_allclose([ref.velocity, ref.acceleration], 0.0)
            np.testing.assert_allclose(ref.zmp, plan.com_position[-1])
    np.testing.assert_allclose(r.desired(t_end - 1e-9), plan.knot_state(plan.t.size - 1), atol=1e-6)


def test_config_is_validated():
    with pytest.raises(ConfigError):
        ReplanningConfig(strategy="sometimes")
    with pytest.raises(ConfigError):
        ReplanningConfig(threshold_x=0.0)


def _cubic(plan, tau):
    from walkman_locomotion.planning.lipm.model import integrate_jerk

    return integrate_jerk(plan.knot_state(0), plan.jerk[0], tau)
