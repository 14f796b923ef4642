"""Frozen configurations of the whole-body torque controller (thesis §5.3, App. A).

The thesis gives the structure (tasks, weights without strict priorities, 1 kHz, low PD gains) but
not the numbers; the defaults below were tuned on the project's WALK-MAN model in MuJoCo (see
tests/unit/test_wbc_closed_loop.py). Task rows are normalised so that weights compare:
centroidal rows are divided by the mass (units m/s^2), contact wrench rows by the weight m g,
torque rows by the torque limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from walkman_locomotion.estimation.config import EstimatorConfig
from walkman_locomotion.exceptions import ConfigError


def _one_per_name(
    label: str,
    names: tuple[str, ...],
    values: tuple[float, ...],
    kind: str,
    ok: Callable[[float], bool],
) -> None:
    """Reject `values` unless there is one `ok` value per name (`label`: the names' field)."""
    if len(names) != len(values) or not all(ok(v) for v in values):
        raise ConfigError(f"{label}={names}, values {values}: expected as many {kind} as names")


def _positive(name: str, value: float, strict: bool = False) -> None:
    if not (math.isfinite(value) and (value > 0.0 if strict else value >= 0.0)):
        raise ConfigError(f"{name}={value}: expected a finite number {'> 0' if strict else '>= 0'}")


@dataclass(frozen=True)
class WbcQpConfig:
    """Weights, gains and contact model of the whole-body QP (Eq. 5.6-5.19).

    Gains are in acceleration units: a_ref = a_des + kp (x_des - x) + kd (v_des - v).
    """

    friction: float = 0.6  # [-] mu of the contact, the cone |f_t| <= mu f_z to respect (5.10)
    friction_margin: float = 0.9  # [-] the QP plans within mu_qp = margin x mu (friction_pyramid)
    min_normal_force: float = 50.0  # [N] f_z >= f_min on a contact foot (unilateral)
    cop_margin: float = 0.01  # [m] sole rectangle shrunk by this for the CoP bound (5.11)
    contact_damping: float = 0.0  # [1/s] Baumgarte term of the no-slip rows (5.9)
    torque_limit_scale: float = 1.0  # [-] fraction of the model's effort limit usable (5.8)
    # Joint position limits (shrunk by the margin) as joint-acceleration bounds: each joint kept
    # slow enough to stop before its limit at `joint_limit_braking`, its velocity brought back to
    # that within `joint_limit_horizon`; 0 leaves them out (standing and bent-knee walking never
    # come near them). Straight-leg walking needs them: the knee stops short of 0 (singular).
    joint_limit_horizon: float = 0.0  # [s]
    joint_limit_margin: float = 0.05  # [rad]
    joint_limit_braking: float = 20.0  # [rad/s^2] the braking planned with, and demanded at most

    com_kp: float = 40.0  # [1/s^2] (5.15)
    com_kd: float = 13.0  # [1/s]
    angular_momentum_kd: float = 5.0  # [1/s] L_dot_ref = -kd L (5.15, L_des = 0)
    base_kp: float = 150.0  # [1/s^2] pelvis orientation (5.17)
    base_kd: float = 25.0  # [1/s]
    foot_kp: float = 400.0  # [1/s^2] swing foot (5.17)
    foot_kd: float = 40.0  # [1/s]
    posture_kp: float = 30.0  # [1/s^2] joint posture: legs and shoulders
    posture_kd: float = 11.0  # [1/s]
    upper_body_kp: float = 200.0  # [1/s^2] joint posture: the rest of the upper body (held fixed)
    upper_body_kd: float = 28.0  # [1/s]

    w_com: float = 1.0  # [-] linear momentum rate (CoM), highest (§5.3.2)
    w_com_z: float = 1.0  # [-] its vertical row
    w_com_y: float = -1.0  # [-] its lateral row (< 0: w_com); low on narrow feet (§3.3.2)
    w_angular_momentum: float = 0.05  # [-] centroidal angular momentum rate
    w_base: float = 0.5  # [-] pelvis upright
    w_foot: float = 1.0  # [-] swing foot pose
    w_posture: float = 1e-3  # [-] legs (and every joint not named below)
    w_upper_body: float = 0.3  # [-] fixed upper-body configuration (§5.3.2), full body only
    w_shoulders: float = 1e-3  # [-] shoulder joints, intentionally low (§5.3.2)
    w_force: float = 2.0  # [-] contact force distribution by foot-CoM distance (5.18)
    w_force_tangential: float = 10.0  # [-] its rows splitting f_t in proportion to f_z (5.18)
    w_torque: float = 1e-4  # [-] joint torque minimisation (5.19), rows tau / tau_max
    # per-joint torque weights replacing w_torque (narrow feet: ankle roll torque held near 0)
    torque_weight_joints: tuple[str, ...] = ()
    torque_weights: tuple[float, ...] = ()  # [-] one per torque_weight_joints name
    w_regularization: float = 1e-6  # [-] on every decision variable, lambda in units of m g
    #   (keeps H positive definite; in newtons it would act as a second force task pulling the
    #   feet's tangential forces to equal shares; w_force is tuned with this scaling)

    upper_body_prefixes: tuple[str, ...] = (  # joint name prefixes of the upper body
        "Waist",
        "Neck",
        "LSh",
        "RSh",
        "LElb",
        "RElb",
        "LFore",
        "RFore",
        "LWr",
        "RWr",
    )
    shoulder_prefixes: tuple[str, ...] = ("LSh", "RSh")  # and of the shoulders

    # A failing tick must stay short: a fallen robot's QP can run thousands of inner iterations,
    # while walking needs few, so 20 x 20 bounds a tick at 400 inner iterations.
    max_iterations: int = 20  # proxsuite outer (ALM) iteration cap
    max_inner_iterations: int = 20  # proxsuite inner iteration cap per outer iteration
    eps_abs: float = 1e-6  # proxsuite absolute tolerance
    # solve over A's null space (control/wbc/equality_elimination.py; the same solution, a smaller
    # problem); False, or A rank-deficient: the full QP with its equalities
    eliminate_equalities: bool = True

    @property
    def friction_pyramid(self) -> float:
        """[-] Half-width of the QP's pyramid |f_x|, |f_y| <= mu_p f_z (5.10).

        Inscribed in the cone of mu_qp = friction_margin x friction (mu_p = mu_qp / sqrt 2), so any
        wrench the QP returns has |f_t| <= mu_qp f_z < mu f_z: the margin absorbs the difference
        between lambda and the wrench the robot realises (model and estimation errors).
        """
        return self.friction_margin * self.friction / math.sqrt(2.0)

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, its value and the range)."""
        _positive("friction", self.friction, strict=True)
        if not 0.0 < self.friction_margin <= 1.0:
            raise ConfigError(f"friction_margin={self.friction_margin}: expected in (0, 1]")
        _positive("min_normal_force", self.min_normal_force)
        _positive("cop_margin", self.cop_margin)
        _positive("torque_limit_scale", self.torque_limit_scale, strict=True)
        _positive("joint_limit_horizon", self.joint_limit_horizon)
        _positive("joint_limit_margin", self.joint_limit_margin)
        _positive("joint_limit_braking", self.joint_limit_braking)
        for name in (
            "contact_damping",
            "com_kp",
            "com_kd",
            "angular_momentum_kd",
            "base_kp",
            "base_kd",
            "foot_kp",
            "foot_kd",
            "posture_kp",
            "posture_kd",
            "upper_body_kp",
            "upper_body_kd",
            "w_com",
            "w_com_z",
            "w_angular_momentum",
            "w_base",
            "w_foot",
            "w_posture",
            "w_upper_body",
            "w_shoulders",
            "w_force",
            "w_force_tangential",
            "w_torque",
        ):
            _positive(name, getattr(self, name))
        _positive("w_regularization", self.w_regularization, strict=True)
        _one_per_name(
            "torque_weight_joints",
            self.torque_weight_joints,
            self.torque_weights,
            "weights >= 0",
            lambda w: math.isfinite(w) and w >= 0.0,
        )
        _positive("eps_abs", self.eps_abs, strict=True)
        if self.max_iterations < 1 or self.max_inner_iterations < 1:
            raise ConfigError(
                f"max_iterations={self.max_iterations}, max_inner_iterations="
                f"{self.max_inner_iterations}: expected >= 1"
            )


@dataclass(frozen=True)
class JointCommandConfig:
    """Joint-level command of App. A (Eq. A.1, K_i = 0): tau_ref dominant, low PD gains.

    q_ref and v_ref are integrated from the QP's joint accelerations over one control period,
    starting from a blend of the previous reference and the measured state (`reset_gain` = 1: from
    the measured state every tick, as in the thesis; < 1: the reference keeps some memory).
    """

    kp: float = 30.0  # [N m/rad] so low the robot cannot stand without tau_ref
    kd: float = 3.0  # [N m s/rad]
    dt: float = 0.001  # [s] control period (1 kHz)
    reset_gain: float = 1.0  # [-] per tick, in (0, 1]
    max_position_error: float = 0.05  # [rad] |q_ref - q| clip
    fallback_kd: float = 20.0  # [N m s/rad] damping of the safe command after repeated failures
    fallback_ticks: int = 20  # consecutive QP failures before damping mode

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, its value and the range)."""
        for name in ("kp", "kd", "max_position_error", "fallback_kd"):
            _positive(name, getattr(self, name))
        _positive("dt", self.dt, strict=True)
        if not 0.0 < self.reset_gain <= 1.0:
            raise ConfigError(f"reset_gain={self.reset_gain}: expected in (0, 1]")
        if self.fallback_ticks < 0:
            raise ConfigError(f"fallback_ticks={self.fallback_ticks}: expected >= 0")


@dataclass(frozen=True)
class WbcConfig:
    """The whole-body controller: robot variant, QP, joint command, estimator."""

    variant: str = "lower_body"  # 'lower_body' or 'full_body'
    foot_size: tuple[float, ...] = (0.32, 0.16)  # [m] length, width
    stance_transition: float = 1.5  # [s] without reference: CoM moved over the feet centre
    sway_amplitude: tuple[float, ...] = (0.0, 0.0, 0.0)  # [m] then CoM sway A sin(2 pi f t)/axis
    sway_frequency: float = 0.5  # [Hz] f of that sway
    sway_ramp: float = 1.0  # [s] the sway amplitude ramped in over this time
    # posture task reference: the standing posture, these joints [rad] replaced (straight legs)
    posture_joints: tuple[str, ...] = ()
    posture_angles: tuple[float, ...] = ()  # [rad] one per posture_joints name
    # a swing foot that is descending and loaded (F/T contact) is a contact from then on: blind
    # steps up land before the schedule's touch-down
    early_touchdown: bool = False
    # [s] a reference stamped before the tick is carried forward to it (second order, contact
    # flags on schedule: control/wbc/reference_extrapolation.py), by at most this; 0: tracked as is
    reference_extrapolation: float = 0.01
    # [s] from the state's stamp to when its command acts (a robot's bus; in lockstep the bridge's
    # `command_delay` ticks, set here by hand): the measured state and the reference are carried
    # that far (the last QP's accelerations) before the QP (control/wbc/actuation_delay.py); 0: none
    actuation_delay: float = 0.0
    # the QP's model update, assembly and solve in the compiled kernel (control/wbc/native/; the
    # same problem and solution); the Python QP if False or if the kernel cannot be built
    native: bool = True
    qp: WbcQpConfig = field(default_factory=WbcQpConfig)
    joint: JointCommandConfig = field(default_factory=JointCommandConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, its value and the range)."""
        if self.variant not in ("lower_body", "full_body"):
            raise ConfigError(f"variant={self.variant!r}: expected 'lower_body' or 'full_body'")
        if len(self.foot_size) != 2 or min(self.foot_size) <= 0:
            raise ConfigError(f"foot_size={self.foot_size}: expected two positive lengths [m]")
        _positive("stance_transition", self.stance_transition)
        _positive("sway_frequency", self.sway_frequency)
        _positive("sway_ramp", self.sway_ramp)
        if not 0.0 <= self.reference_extrapolation <= 0.1:
            raise ConfigError(
                f"reference_extrapolation={self.reference_extrapolation}: expected in [0, 0.1] s"
            )
        if not 0.0 <= self.actuation_delay <= 0.01:
            raise ConfigError(f"actuation_delay={self.actuation_delay}: expected in [0, 0.01] s")
        _one_per_name(
            "posture_joints",
            self.posture_joints,
            self.posture_angles,
            "finite angles",
            math.isfinite,
        )
        if len(self.sway_amplitude) != 3 or not all(math.isfinite(a) for a in self.sway_amplitude):
            raise ConfigError(
                f"sway_amplitude={self.sway_amplitude}: expected three finite numbers [m]"
            )


__all__ = ["EstimatorConfig", "JointCommandConfig", "WbcConfig", "WbcQpConfig"]
