"""Configuration of the simulator (`SimConfig`) and of the bridge node (`BridgeConfig`).

Frozen dataclasses with defaults and units, validated in ``__post_init__`` (STYLE P5). The node
declares `BridgeConfig` and the scalar fields of `SimConfig` as ROS parameters; terrain and
disturbances travel as JSON strings (the orchestrator passes nested data that way).
"""

from __future__ import annotations

import dataclasses
import json
import math
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from walkman_description.params import DEFAULT_FOOT_SIZE
from walkman_locomotion.exceptions import ConfigError
from walkman_sim_bridge.balls import Ball, ball_from_dict
from walkman_sim_bridge.perturbations import Disturbance, disturbance_from_dict
from walkman_sim_bridge.terrain import TerrainElement, terrain_from_dict

VARIANTS = ("lower_body", "full_body")
MODES = ("lockstep", "realtime")
EXECUTORS = ("single", "events")


@dataclass(frozen=True)
class SensorNoise:
    """Gaussian white noise standard deviations added to the readings (0 = exact, the default).

    Attributes:
        q: encoder position [rad].  v: encoder velocity [rad/s].  tau: joint torque [N m].
        gyro: [rad/s].  accel: [m/s^2].  force: F/T force [N].  torque: F/T torque [N m].
    """

    q: float = 0.0  # [rad]
    v: float = 0.0  # [rad/s]
    tau: float = 0.0  # [N m]
    gyro: float = 0.0  # [rad/s]
    accel: float = 0.0  # [m/s^2]
    force: float = 0.0  # [N]
    torque: float = 0.0  # [N m]

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, the value and what is expected)."""
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(
                    f"noise.{f.name} = {value}, expected a finite standard deviation >= 0"
                )

    @property
    def any(self) -> bool:
        """True if any standard deviation is non-zero."""
        return any(getattr(self, f.name) > 0.0 for f in dataclasses.fields(self))


@dataclass(frozen=True)
class SimConfig:
    """The simulated robot and world.

    Attributes:
        variant: 'lower_body' (legs + pelvis + 20 kg load, ch. 3) or 'full_body'.
        foot_size: foot box (length, width) [m].
        physics_rate: MuJoCo step rate [Hz]; the joint law (App. A) is applied at this rate.
        control_rate: command / sensor rate [Hz]; physics_rate must be a multiple of it.
        friction: sliding friction coefficient of floor and terrain [-].
        publish_ground_truth: also return the pelvis ground truth (simulation only).
        seed: noise generator seed (reset re-seeds: runs are reproducible).
        settle_time: simulated time under the hold command at reset before t = 0 [s].
        settle_kp: hold-command stiffness [N m/rad].
        settle_kd: hold-command damping [N m s/rad].
        noise: sensor noise.
        terrain: terrain elements (records or their dict form, see terrain.py).
        disturbances: pushes (records or dicts, see perturbations.py).
        balls: thrown balls, MuJoCo free bodies (records or dicts, see balls.py).
    """

    variant: str = "lower_body"
    foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE  # [m] (length, width)
    physics_rate: float = 1000.0  # [Hz]
    control_rate: float = 1000.0  # [Hz]
    friction: float = 1.0  # [-]
    publish_ground_truth: bool = False
    seed: int = 0
    settle_time: float = 2.0  # [s]
    settle_kp: float = 3000.0  # [N m/rad]
    settle_kd: float = 500.0  # [N m s/rad]
    noise: SensorNoise = field(default_factory=SensorNoise)
    terrain: tuple[TerrainElement, ...] = ()
    disturbances: tuple[Disturbance, ...] = ()
    balls: tuple[Ball, ...] = ()

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, the value and what is expected)."""
        if self.variant not in VARIANTS:
            raise ConfigError(f"variant = {self.variant!r}, expected one of {VARIANTS}")
        if len(self.foot_size) != 2 or not all(math.isfinite(v) and v > 0 for v in self.foot_size):
            raise ConfigError(f"foot_size = {self.foot_size!r}, expected (length, width) > 0 in m")
        for name in ("physics_rate", "control_rate", "friction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"{name} = {value}, expected a positive number")
        ratio = self.physics_rate / self.control_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ConfigError(
                f"physics_rate {self.physics_rate} Hz must be an integer multiple of "
                f"control_rate {self.control_rate} Hz"
            )
        for name in ("settle_time", "settle_kp", "settle_kd"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{name} = {value}, expected >= 0")
        if isinstance(self.noise, Mapping):
            names = [f.name for f in dataclasses.fields(SensorNoise)]
            if set(self.noise) - set(names):
                raise ConfigError(f"noise keys {sorted(self.noise)}, expected some of {names}")
            object.__setattr__(self, "noise", SensorNoise(**self.noise))
        object.__setattr__(self, "foot_size", tuple(float(v) for v in self.foot_size))
        object.__setattr__(self, "terrain", tuple(terrain_from_dict(t) for t in self.terrain))
        object.__setattr__(
            self, "disturbances", tuple(disturbance_from_dict(d) for d in self.disturbances)
        )
        object.__setattr__(self, "balls", tuple(ball_from_dict(b) for b in self.balls))

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.physics_rate / self.control_rate))


@dataclass(frozen=True)
class BridgeConfig:
    """Parameters of the bridge node itself (the simulator's are `SimConfig`'s).

    Attributes:
        mode: 'lockstep' (advance on the answer to the last state) or 'realtime' (wall paced).
        command_delay: lockstep: the step from state k applies the answer to state k - this
            [ticks]; 0: to state k itself (the controller and the simulator take turns); 1: one
            control period of actuation delay, as on a robot's bus, and the simulator steps
            while the controller computes (deterministic too). The first states are answered
            by the answer to the initial state.
        duration: stop (exit 0) at this sim time [s]; 0 = run until stopped.
        command_timeout: realtime: no command for this long (wall) -> damping mode [s].
        damping_kd: joint damping of the safe command [N m s/rad].
        expected_subscribers: start once /joint_states has this many subscribers (and
            /joint_command a publisher).
        startup_readers: start once every other published topic has this many readers (the
            orchestrator's recorder: 1), so the recording misses nothing.
        startup_republish: once matched, the initial state is published, then again at this
            period until answered [s] (for a controller whose first answer could be lost; the
            project's controllers hold their answer until it reaches the bridge and recorder);
            lockstep: a state left unanswered this long is published again too (the controllers
            read the sensors best effort, `walkman_msgs_py.qos.reader_qos_for`).
        executor: 'single' (rclpy SingleThreadedExecutor) or 'events' (rclpy.experimental
            EventsExecutor).
        terrain: JSON list of terrain dicts (see terrain.py).
        disturbances: JSON list of disturbance dicts (see perturbations.py).
    """

    mode: str = "lockstep"
    command_delay: int = 0  # [ticks]
    duration: float = 0.0  # [s]
    command_timeout: float = 0.1  # [s]
    damping_kd: float = 30.0  # [N m s/rad]
    expected_subscribers: int = 1
    startup_readers: int = 0
    startup_republish: float = 1.0  # [s]
    executor: str = "events"
    terrain: str = "[]"
    disturbances: str = "[]"

    def __post_init__(self) -> None:
        """Validate the fields (ConfigError names the field, the value and what is expected)."""
        if self.mode not in MODES:
            raise ConfigError(f"mode = {self.mode!r}, expected one of {MODES}")
        if self.executor not in EXECUTORS:
            raise ConfigError(f"executor = {self.executor!r}, expected one of {EXECUTORS}")
        for name in ("duration", "command_timeout", "damping_kd", "startup_republish"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{name} = {value}, expected >= 0")
        for name in ("command_delay", "expected_subscribers", "startup_readers"):
            if getattr(self, name) < 0:
                raise ConfigError(f"{name} = {getattr(self, name)}, expected >= 0")
        self.world()  # raises on malformed JSON

    def world(self) -> tuple[list[Any], list[Any]]:
        """(terrain dicts, disturbance dicts) decoded from the JSON parameters."""
        return _json_list("terrain", self.terrain), _json_list("disturbances", self.disturbances)


def _json_list(name: str, text: str) -> list[Any]:
    try:
        value = json.loads(text) if text.strip() else []
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{name} parameter is not JSON ({exc}): {text!r}") from exc
    if not isinstance(value, list):
        raise ConfigError(f"{name} parameter must be a JSON list, got {text!r}")
    return value


_STRUCTURED = ("terrain", "disturbances", "balls")


def _scalar_fields_class() -> type:
    """A dataclass with SimConfig's fields except the structured ones (same types and defaults)."""
    hints = typing.get_type_hints(SimConfig)
    spec = []
    for f in dataclasses.fields(SimConfig):
        if f.name in _STRUCTURED:
            continue
        default = (
            dataclasses.field(default_factory=f.default_factory)
            if f.default is dataclasses.MISSING
            else dataclasses.field(default=f.default)
        )
        spec.append((f.name, hints[f.name], default))
    made = dataclasses.make_dataclass("SimParameters", spec, frozen=True)
    made.__doc__ = SimConfig.__doc__  # its Attributes document the fields (docs/parameters.md)
    return made


SimParameters = _scalar_fields_class()
"""SimConfig without terrain/disturbances: the part that maps onto plain ROS parameters."""


def sim_config_from_parameters(
    params: Any, terrain: Sequence[Any] = (), disturbances: Sequence[Any] = ()
) -> SimConfig:
    """SimConfig from a SimParameters instance plus the structured world parts.

    `disturbances` holds pushes and thrown balls (balls.py: dicts with `"kind": "ball"`, or Ball
    records); the bridge's `disturbances` parameter carries both.
    """
    values = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}

    def is_ball(d: Any) -> bool:
        return isinstance(d, Ball) or (isinstance(d, Mapping) and d.get("kind") == "ball")

    balls = tuple(ball_from_dict(d) for d in disturbances if is_ball(d))
    pushes = tuple(d for d in disturbances if not is_ball(d))
    return SimConfig(**values, terrain=tuple(terrain), disturbances=pushes, balls=balls)
