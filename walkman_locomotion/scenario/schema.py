"""Scenario schema: frozen dataclasses of a `scenarios/*.yaml` file (see docs/scenarios.md).

A scenario says which robot runs, on which terrain, for how long, with which pushes and commands,
which nodes (with which parameters) run, how a fall is detected and which criteria pass the run.
`loader.load_scenario` builds these records from YAML and raises `ScenarioError` naming the file
and the field path for every wrong field. Units: SI, angles in radians, times in sim seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

VARIANTS = ("lower_body", "full_body")
MODES = ("lockstep", "realtime")
DRIVERS = ("mujoco", "rigid_body")  # the sim_bridge node's module: docs/driver.md
SIDES = ("left", "right")
FOOTSTEP_FRAMES = ("odom", "l_sole", "r_sole")
FOOT_PLACEMENTS = ("mpc", "forward_model", "none")
"""How footholds react to disturbances (`Scenario.foot_placement`, docs/scenarios.md): 'mpc' the
footstep-optimizing MPC (eq. 3.7-3.8), 'forward_model' the predefined-footstep MPC (eq. 3.4) with
the chapter-4 `forward_model_replanner` node, 'none' the predefined-footstep MPC alone."""
FOOT_PLACEMENT_OPTIMIZE = {"mpc": True, "forward_model": False, "none": False}
"""The mpc_planner's `walking.optimize_footsteps` each foot placement sets."""
REPLANNER = "forward_model_replanner"
"""The node key `foot_placement: forward_model` adds to the graph."""
DISTURBANCE_KINDS = ("push", "ball")


@dataclass(frozen=True)
class RobotSpec:
    """Which robot model runs.

    Attributes:
        variant: 'lower_body' (legs + pelvis) or 'full_body'.
        foot_size: sole (length, width) [m]; None = the model's default.
    """

    variant: str = "lower_body"
    foot_size: tuple[float, float] | None = None


@dataclass(frozen=True)
class PhysicsSpec:
    """Simulation rates and contact.

    Attributes:
        rate: physics step rate [Hz].
        control_rate: control tick rate [Hz] (`rate` is an integer multiple of it).
        friction: sliding friction coefficient of floor and terrain [-].
    """

    rate: float = 1000.0
    control_rate: float = 1000.0
    friction: float = 1.0


@dataclass(frozen=True)
class FlatTerrain:
    """The ground plane z = 0 (always present; listing it changes nothing)."""

    type: str = "flat"


@dataclass(frozen=True)
class BoxTerrain:
    """A static box (a step, a stair tread, an obstacle).

    Attributes:
        size: full extents (x, y, z) [m].
        position: centre in `world` [m].
        yaw: rotation about z [rad].
    """

    size: tuple[float, float, float]
    position: tuple[float, float, float]
    yaw: float = 0.0
    type: str = "box"


@dataclass(frozen=True)
class SlopeTerrain:
    """An inclined plate rising from the floor at (start_x, start_y) along its heading `yaw`.

    Attributes:
        angle: inclination [rad], in (0, pi/3].
        start_x: x of the bottom edge centre [m].  start_y: its y [m].
        length: horizontal run of the slope [m].  width: extent across it [m].
        yaw: heading of the rise about z [rad] (0: rises towards +x).
        thickness: plate thickness [m].
    """

    angle: float
    start_x: float
    length: float
    width: float = 2.0
    start_y: float = 0.0
    yaw: float = 0.0
    thickness: float = 0.1
    type: str = "slope"


TerrainSpec = FlatTerrain | BoxTerrain | SlopeTerrain


@dataclass(frozen=True)
class Disturbance:
    """An external wrench applied to a body for a while (a push).

    Attributes:
        t: start [s].  duration: [s].  body: MJCF body name (e.g. 'Waist').
        force: (3,) [N] in `world`.  torque: (3,) [N m] in `world`.
    """

    t: float
    duration: float
    body: str
    force: tuple[float, float, float]
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BallThrow:
    """A ball released at sim time `t`: a MuJoCo free body that collides with the robot.

    Until `t` the ball rests far from the robot; at `t` it is set to `position` with `velocity`
    and flies ballistically (gravity, no drag) until it hits something.

    Attributes:
        t: release time [s].  mass: [kg].  radius: [m].
        position: (3,) release position of its centre in `world` [m].
        velocity: (3,) release velocity in `world` [m/s].
    """

    t: float
    mass: float
    radius: float
    position: tuple[float, float, float]
    velocity: tuple[float, float, float]


DisturbanceSpec = Disturbance | BallThrow


@dataclass(frozen=True)
class VelocityCommand:
    """From sim time `t` on, walk with base-frame velocity (vx, vy [m/s], wz [rad/s])."""

    t: float
    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0


@dataclass(frozen=True)
class FootstepSpec:
    """One step of a footstep command (durations 0 = planner default).

    Attributes:
        side: 'left' or 'right'.  position: (3,) sole position [m] in the plan frame.  yaw: [rad].
        swing_height: [m].  swing_duration: [s].  transfer_duration: [s].
    """

    side: str
    position: tuple[float, float, float]
    yaw: float = 0.0
    swing_height: float = 0.0
    swing_duration: float = 0.0
    transfer_duration: float = 0.0


@dataclass(frozen=True)
class FootstepCommand:
    """At sim time `t`, send a footstep plan expressed in `frame_id` (odom, l_sole or r_sole)."""

    t: float
    frame_id: str
    steps: tuple[FootstepSpec, ...]


CommandSpec = VelocityCommand | FootstepCommand


@dataclass(frozen=True)
class FallRule:
    """How a fall is detected on the recording (rules: `criteria.FALL_RULES`).

    Attributes:
        rule: rule name, e.g. 'pelvis_height_below'.
        args: the rule's arguments, e.g. {'threshold': 0.5} [m].
    """

    rule: str = "pelvis_height_below"
    args: dict[str, Any] = field(default_factory=lambda: {"threshold": 0.5})


@dataclass(frozen=True)
class Criterion:
    """One pass/fail check: `min <= metric(run, **args) <= max` (metrics: `criteria.METRICS`).

    Attributes:
        metric: metric name.
        args: metric arguments (e.g. {'topic': '/imu'}).
        min: lower bound or None.  max: upper bound or None (at least one is set).
    """

    metric: str
    args: dict[str, Any] = field(default_factory=dict)
    min: float | None = None
    max: float | None = None


@dataclass(frozen=True)
class Scenario:
    """A complete scenario.

    Attributes:
        name: identifier (defaults to the file stem).
        description: one line for `walkman list`.
        robot: the robot model.
        duration: simulated time to run [s].
        mode: 'lockstep' (deterministic, as fast as possible) or 'realtime' (wall-clock paced).
        driver: the driver run as node `sim_bridge`: 'mujoco' or 'rigid_body' (docs/driver.md).
        physics: simulation rates.
        terrain: terrain pieces (default: flat ground).
        disturbances: pushes (`Disturbance`) and thrown balls (`BallThrow`), in file order.
        commands: the command schedule (velocity or footstep commands at sim times).
        nodes: node key (orchestrator registry) -> ROS parameters of that node.
        foot_placement: one of FOOT_PLACEMENTS, or None: the nodes as `nodes` lists them (the
            orchestrator applies it: `orchestrator.foot_placement`).
        fall: the fall rule.
        criteria: the pass/fail checks.
        source: the file it was loaded from (None when built in code).
    """

    name: str
    duration: float
    description: str = ""
    robot: RobotSpec = field(default_factory=RobotSpec)
    mode: str = "lockstep"
    driver: str = "mujoco"
    physics: PhysicsSpec = field(default_factory=PhysicsSpec)
    terrain: tuple[TerrainSpec, ...] = (FlatTerrain(),)
    disturbances: tuple[DisturbanceSpec, ...] = ()
    commands: tuple[CommandSpec, ...] = ()
    nodes: dict[str, dict[str, Any]] = field(default_factory=dict)
    foot_placement: str | None = None
    fall: FallRule = field(default_factory=FallRule)
    criteria: tuple[Criterion, ...] = ()
    source: Path | None = None

    @property
    def pushes(self) -> tuple[Disturbance, ...]:
        """The disturbances that are pushes (applied wrenches)."""
        return tuple(d for d in self.disturbances if isinstance(d, Disturbance))

    @property
    def balls(self) -> tuple[BallThrow, ...]:
        """The disturbances that are thrown balls."""
        return tuple(d for d in self.disturbances if isinstance(d, BallThrow))
