"""Load and validate a scenario YAML file into `schema.Scenario` (docs/scenarios.md).

Every wrong field, wrong type or unknown key raises `ScenarioError` naming the file, the field path
(e.g. `disturbances[1].force`) and what was expected; nothing is started before a file loads.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import yaml

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.scenario import criteria
from walkman_locomotion.scenario.fields import (
    FieldReader,
    UniqueKeyLoader,
    join,
    node_parameters,
    opt,
)
from walkman_locomotion.scenario.schema import (
    DISTURBANCE_KINDS,
    DRIVERS,
    FOOT_PLACEMENT_OPTIMIZE,
    FOOT_PLACEMENTS,
    FOOTSTEP_FRAMES,
    MODES,
    REPLANNER,
    SIDES,
    VARIANTS,
    BallThrow,
    BoxTerrain,
    CommandSpec,
    Criterion,
    Disturbance,
    DisturbanceSpec,
    FallRule,
    FlatTerrain,
    FootstepCommand,
    FootstepSpec,
    PhysicsSpec,
    RobotSpec,
    Scenario,
    SlopeTerrain,
    TerrainSpec,
    VelocityCommand,
)

_NAME = re.compile(r"^[a-z0-9][a-z0-9_\-]*$")


def _robot(ctx: FieldReader, v: Any, path: str) -> RobotSpec:
    d = ctx.mapping(v, path, optional=("variant", "foot_size"))
    return RobotSpec(
        variant=opt(ctx, d, "variant", path, "lower_body", lambda x, p: ctx.string(x, p, VARIANTS)),
        foot_size=opt(
            ctx,
            d,
            "foot_size",
            path,
            None,
            lambda x, p: ctx.vector(x, p, 2, "[length, width] in m", 0.0, True),
        ),
    )


def _physics(ctx: FieldReader, v: Any, path: str) -> PhysicsSpec:
    d = ctx.mapping(v, path, optional=("rate", "control_rate", "friction"))

    def positive(x: Any, p: str) -> float:
        return ctx.number(x, p, 0.0, strict_lo=True)

    rate = opt(ctx, d, "rate", path, 1000.0, positive)
    control = opt(ctx, d, "control_rate", path, 1000.0, positive)
    ratio = rate / control
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ctx.error(
            join(path, "control_rate"), f"a rate dividing physics.rate = {rate} Hz", control
        )
    return PhysicsSpec(rate, control, opt(ctx, d, "friction", path, 1.0, positive))


_TERRAIN_KEYS = {
    "flat": ((), ()),
    "box": (("size", "position"), ("yaw",)),
    "slope": (("angle", "start_x", "length"), ("width", "start_y", "yaw", "thickness")),
}


def _terrain(ctx: FieldReader, v: Any, path: str) -> TerrainSpec:
    if not isinstance(v, dict) or "type" not in v:
        raise ctx.error(path, f"a mapping with a 'type' in {sorted(_TERRAIN_KEYS)}", v)
    kind = ctx.string(v["type"], join(path, "type"), sorted(_TERRAIN_KEYS))
    required, optional = _TERRAIN_KEYS[kind]
    d = ctx.mapping(v, path, ("type", *required), optional)

    def positive(x: Any, p: str) -> float:
        return ctx.number(x, p, 0.0, strict_lo=True)

    if kind == "flat":
        return FlatTerrain()
    if kind == "box":
        return BoxTerrain(
            size=ctx.vector(d["size"], join(path, "size"), 3, "[x, y, z] in m", 0.0, True),  # type: ignore[arg-type]
            position=ctx.vector(d["position"], join(path, "position"), 3, "[x, y, z] in m"),  # type: ignore[arg-type]
            yaw=opt(ctx, d, "yaw", path, 0.0, ctx.number),
        )
    angle = ctx.number(d["angle"], join(path, "angle"), 0.0, math.pi / 3, strict_lo=True)
    return SlopeTerrain(
        angle=angle,
        start_x=ctx.number(d["start_x"], join(path, "start_x")),
        length=positive(d["length"], join(path, "length")),
        width=opt(ctx, d, "width", path, 2.0, positive),
        start_y=opt(ctx, d, "start_y", path, 0.0, ctx.number),
        yaw=opt(ctx, d, "yaw", path, 0.0, ctx.number),
        thickness=opt(ctx, d, "thickness", path, 0.1, positive),
    )


def _ball(ctx: FieldReader, d: dict[str, Any], path: str) -> BallThrow:
    d = ctx.mapping(d, path, ("kind", "t", "mass", "radius", "position", "velocity"))
    return BallThrow(
        t=ctx.number(d["t"], join(path, "t"), 0.0),
        mass=ctx.number(d["mass"], join(path, "mass"), 0.0, strict_lo=True),
        radius=ctx.number(d["radius"], join(path, "radius"), 0.0, strict_lo=True),
        position=ctx.vector(d["position"], join(path, "position"), 3, "[x, y, z] in m"),  # type: ignore[arg-type]
        velocity=ctx.vector(d["velocity"], join(path, "velocity"), 3, "[vx, vy, vz] in m/s"),  # type: ignore[arg-type]
    )


def _disturbance(ctx: FieldReader, v: Any, path: str) -> DisturbanceSpec:
    kind = "push"
    if isinstance(v, dict) and "kind" in v:
        kind = ctx.string(v["kind"], join(path, "kind"), DISTURBANCE_KINDS)
    if kind == "ball":
        return _ball(ctx, v, path)
    d = ctx.mapping(v, path, ("t", "duration", "body", "force"), ("kind", "torque"))
    return Disturbance(
        t=ctx.number(d["t"], join(path, "t"), 0.0),
        duration=ctx.number(d["duration"], join(path, "duration"), 0.0, strict_lo=True),
        body=ctx.string(d["body"], join(path, "body")),
        force=ctx.vector(d["force"], join(path, "force"), 3, "[fx, fy, fz] in N"),  # type: ignore[arg-type]
        torque=opt(
            ctx,
            d,
            "torque",
            path,
            (0.0, 0.0, 0.0),
            lambda x, p: ctx.vector(x, p, 3, "[tx, ty, tz] in N m"),
        ),
    )


def _step(ctx: FieldReader, v: Any, path: str) -> FootstepSpec:
    d = ctx.mapping(
        v,
        path,
        ("side", "position"),
        ("yaw", "swing_height", "swing_duration", "transfer_duration"),
    )
    nonneg = lambda x, p: ctx.number(x, p, 0.0)  # noqa: E731
    return FootstepSpec(
        side=ctx.string(d["side"], join(path, "side"), SIDES),
        position=ctx.vector(d["position"], join(path, "position"), 3, "[x, y, z] in m"),  # type: ignore[arg-type]
        yaw=opt(ctx, d, "yaw", path, 0.0, ctx.number),
        swing_height=opt(ctx, d, "swing_height", path, 0.0, nonneg),
        swing_duration=opt(ctx, d, "swing_duration", path, 0.0, nonneg),
        transfer_duration=opt(ctx, d, "transfer_duration", path, 0.0, nonneg),
    )


def _command(ctx: FieldReader, v: Any, path: str) -> CommandSpec:
    d = ctx.mapping(v, path, ("t",), ("cmd_vel", "footsteps"))
    t = ctx.number(d["t"], join(path, "t"), 0.0)
    if ("cmd_vel" in d) == ("footsteps" in d):
        raise ctx.error(path, "exactly one of 'cmd_vel' or 'footsteps' besides 't'", sorted(d))
    if "cmd_vel" in d:
        p = join(path, "cmd_vel")
        c = ctx.mapping(d["cmd_vel"], p, optional=("vx", "vy", "wz"))
        return VelocityCommand(t, *(opt(ctx, c, k, p, 0.0, ctx.number) for k in ("vx", "vy", "wz")))
    p = join(path, "footsteps")
    f = ctx.mapping(d["footsteps"], p, ("steps",), ("frame_id",))
    steps = ctx.seq(f["steps"], join(p, "steps"))
    if not steps:
        raise ctx.error(join(p, "steps"), "at least one step", steps)
    return FootstepCommand(
        t,
        opt(ctx, f, "frame_id", p, "odom", lambda x, q: ctx.string(x, q, FOOTSTEP_FRAMES)),
        tuple(_step(ctx, s, f"{p}.steps[{i}]") for i, s in enumerate(steps)),
    )


def _with_args(
    ctx: FieldReader,
    d: dict[str, Any],
    path: str,
    fn: Callable[..., Any],
    reserved: tuple[str, ...],
) -> dict[str, Any]:
    args = {k: x for k, x in d.items() if k not in reserved}
    problems = criteria.arg_problems(fn, args)
    if problems:
        raise ctx.error(path, "; ".join(problems))
    return args


def _fall(ctx: FieldReader, v: Any, path: str) -> FallRule:
    d = ctx.mapping(
        v, path, ("rule",), [k for k in v if k != "rule"] if isinstance(v, dict) else ()
    )
    rule = ctx.string(d["rule"], join(path, "rule"), sorted(criteria.FALL_RULES))
    return FallRule(rule, _with_args(ctx, d, path, criteria.FALL_RULES[rule], ("rule",)))


def _criterion(ctx: FieldReader, v: Any, path: str) -> Criterion:
    d = ctx.mapping(
        v, path, ("metric",), [k for k in v if k != "metric"] if isinstance(v, dict) else ()
    )
    name = ctx.string(d["metric"], join(path, "metric"), sorted(criteria.METRICS))
    info = criteria.METRICS[name]
    lo = opt(ctx, d, "min", path, None, ctx.number)
    hi = opt(ctx, d, "max", path, None, ctx.number)
    if lo is None and hi is None and not info.boolean:
        raise ctx.error(path, f"a bound 'min' and/or 'max' for metric '{name}' [{info.unit}]")
    return Criterion(name, _with_args(ctx, d, path, info.fn, ("metric", "min", "max")), lo, hi)


def _foot_placement(ctx: FieldReader, v: Any, nodes: dict[str, dict[str, Any]]) -> str:
    """`foot_placement`: one of FOOT_PLACEMENTS, on a walking graph, not contradicted by `nodes`."""
    choice = ctx.string(v, "foot_placement", FOOT_PLACEMENTS)
    if "mpc_planner" not in nodes:
        raise ctx.error(
            "foot_placement",
            "a walking graph: the MPC it configures under nodes.mpc_planner",
            sorted(nodes),
        )
    walking = nodes["mpc_planner"].get("walking")
    optimize = walking.get("optimize_footsteps") if isinstance(walking, dict) else None
    implied = FOOT_PLACEMENT_OPTIMIZE[choice]
    if optimize is not None and optimize != implied:
        raise ctx.error(
            "nodes.mpc_planner.walking.optimize_footsteps",
            f"{implied} or unset (foot_placement: {choice} sets it)",
            optimize,
        )
    if REPLANNER in nodes and choice != "forward_model":
        raise ctx.error(
            f"nodes.{REPLANNER}",
            f"no such node with foot_placement: {choice} (it runs with forward_model only)",
        )
    return choice


_TOP_REQUIRED = ("duration",)
_TOP_OPTIONAL = (
    "name",
    "description",
    "robot",
    "mode",
    "driver",
    "physics",
    "terrain",
    "disturbances",
    "commands",
    "nodes",
    "foot_placement",
    "fall",
    "criteria",
)


def parse_scenario(
    data: Any, source: str, node_keys: Iterable[str], default_name: str = ""
) -> Scenario:
    """Validate already-parsed YAML data into a Scenario (`source` names it in errors)."""
    ctx = FieldReader(source)
    d = ctx.mapping(data, "", _TOP_REQUIRED, _TOP_OPTIONAL)
    name = opt(ctx, d, "name", "", default_name, ctx.string)
    if not _NAME.match(name):
        raise ctx.error("name", "lowercase letters, digits, '_' or '-'", name)
    commands = tuple(
        _command(ctx, c, f"commands[{i}]")
        for i, c in enumerate(ctx.seq(d.get("commands"), "commands"))
    )
    for i in range(1, len(commands)):
        if commands[i].t < commands[i - 1].t:
            raise ctx.error(
                f"commands[{i}].t",
                f"commands sorted by time (>= {commands[i - 1].t})",
                commands[i].t,
            )
    terrain = ctx.seq(d.get("terrain"), "terrain")
    nodes = node_parameters(ctx, d.get("nodes") or {}, "nodes", node_keys)
    placement = opt(ctx, d, "foot_placement", "", None, lambda x, p: _foot_placement(ctx, x, nodes))
    return Scenario(
        name=name,
        description=opt(ctx, d, "description", "", "", ctx.string),
        robot=_robot(ctx, d.get("robot") or {}, "robot"),
        duration=ctx.number(d["duration"], "duration", 0.0, strict_lo=True),
        mode=opt(ctx, d, "mode", "", "lockstep", lambda x, p: ctx.string(x, p, MODES)),
        driver=opt(ctx, d, "driver", "", "mujoco", lambda x, p: ctx.string(x, p, DRIVERS)),
        physics=_physics(ctx, d.get("physics") or {}, "physics"),
        terrain=tuple(_terrain(ctx, t, f"terrain[{i}]") for i, t in enumerate(terrain))
        or (FlatTerrain(),),
        disturbances=tuple(
            _disturbance(ctx, x, f"disturbances[{i}]")
            for i, x in enumerate(ctx.seq(d.get("disturbances"), "disturbances"))
        ),
        commands=commands,
        nodes=nodes,
        foot_placement=placement,
        fall=_fall(ctx, d["fall"], "fall") if d.get("fall") is not None else FallRule(),
        criteria=tuple(
            _criterion(ctx, c, f"criteria[{i}]")
            for i, c in enumerate(ctx.seq(d.get("criteria"), "criteria"))
        ),
    )


def load_scenario(
    path: Path | str, node_keys: Iterable[str] | None = None, default_name: str | None = None
) -> Scenario:
    """Load `path` into a Scenario.

    Args:
        path: a scenario YAML file.
        node_keys: allowed keys under `nodes` (default: the orchestrator's NODE_MODULES).
        default_name: name if the file has none (default: the file stem).

    Raises:
        ScenarioError: unreadable file, YAML syntax error, or any invalid field (with its path).
    """
    p = Path(path)
    if node_keys is None:
        from walkman_locomotion.orchestrator.registry import NODE_MODULES

        node_keys = NODE_MODULES
    try:
        data = yaml.load(p.read_text(), Loader=UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except OSError as e:
        raise ScenarioError(f"{p}: cannot read scenario file: {e.strerror}") from e
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = " ".join(str(getattr(e, "problem", None) or e).split())
        raise ScenarioError(f"{p}: invalid YAML{where}: {what}") from e
    scenario = parse_scenario(data, str(p), list(node_keys), default_name=default_name or p.stem)
    return Scenario(**{**scenario.__dict__, "source": p})
