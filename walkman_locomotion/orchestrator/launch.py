"""Plan a run: which nodes start, in which order, with which ROS parameters files and command lines.

Order: the recorder (waited for, so nothing is missed), the scenario node, the scenario's other
nodes in file order, the sim bridge last (it starts the clock). Parameters: what the scenario
implies (`registry.scenario_parameters`) with the scenario's `nodes.KEY` mapping on top. When a
node's config dataclasses are registered, unknown parameter names and wrong types are rejected
here, with the file and field path, before any process starts (ROS would ignore them silently).
"""

from __future__ import annotations

import dataclasses
import importlib
import sys
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from walkman_locomotion.exceptions import ScenarioError
from walkman_locomotion.orchestrator.foot_placement import with_foot_placement
from walkman_locomotion.orchestrator.registry import (
    DRIVER_MODULES,
    NODE_MODULES,
    RECORDER,
    SCENARIO,
    SIM_BRIDGE,
    NodeEntry,
    scenario_parameters,
    shared_processes,
)
from walkman_locomotion.scenario.schema import Scenario

BUILTIN_PARAMETERS = {
    "use_sim_time": bool,
    "startup_readers": int,
    "journal": str,
    "journal_topics": str,
}  # (nodes/runtime: startup.py, journal.py)


@dataclass(frozen=True)
class PlannedNode:
    """One node of a run.

    Attributes:
        key: registry key (= ROS node name).  entry: its registry entry.
        params: ROS parameters (dotted names).  params_file: where they are written.
    """

    key: str
    entry: NodeEntry
    params: dict[str, Any]
    params_file: Path
    guests: tuple[PlannedNode, ...] = ()  # nodes run in this node's process (SHARED_PROCESSES)

    @property
    def module(self) -> str:
        """The Python module run with -m."""
        return self.entry.module

    def argv(self) -> list[str]:
        """`python -m MODULE --ros-args -r __node:=KEY --params-file FILE`.

        No renaming with guests: every node of the process keeps its own name (= its key).
        """
        rename = [] if self.guests else ["-r", f"__node:={self.key}"]
        return [
            sys.executable,
            "-m",
            self.module,
            "--ros-args",
            *rename,
            "--params-file",
            str(self.params_file),
        ]


def flatten(params: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mappings -> dotted names: {'mpc': {'horizon': 16}} -> {'mpc.horizon': 16}."""
    out: dict[str, Any] = {}
    for k, v in params.items():
        if isinstance(v, dict):
            out.update(flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def config_fields(spec: str) -> dict[str, type]:
    """Dotted parameter name -> Python type of the config dataclass(es) 'mod:Class[,mod:Class]'."""
    out: dict[str, type] = {}

    def visit(cls: type, prefix: str) -> None:
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            hint = hints[f.name]
            if dataclasses.is_dataclass(hint):
                visit(hint, f"{prefix}{f.name}.")  # type: ignore[arg-type]
            else:
                out[prefix + f.name] = hint

    for part in filter(None, spec.split(",")):
        module, _, name = part.partition(":")
        visit(getattr(importlib.import_module(module), name), "")
    return out


def _coerce(source: str, path: str, value: Any, hint: Any) -> Any:
    """Check `value` against a config field type; ints become floats for float fields."""
    elem = None
    if typing.get_origin(hint) is tuple:
        elem = next((a for a in typing.get_args(hint) if a is not Ellipsis), float)
        if not isinstance(value, list):
            raise ScenarioError(
                f"{source}: {path}: expected a list of {elem.__name__}, got {value!r}"
            )
        return [_coerce(source, f"{path}[{i}]", v, elem) for i, v in enumerate(value)]
    ok = {
        float: isinstance(value, (int, float)) and not isinstance(value, bool),
        bool: isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        str: isinstance(value, str),
    }.get(hint, True)
    if not ok:
        raise ScenarioError(
            f"{source}: {path}: expected {getattr(hint, '__name__', hint)}, got {value!r}"
        )
    return float(value) if hint is float else value


def check_parameters(
    source: str, key: str, entry: NodeEntry, params: dict[str, Any]
) -> dict[str, Any]:
    """Validate the scenario's parameters of node `key` against its config; returns them coerced.

    Raises:
        ScenarioError: unknown name or wrong type, naming `nodes.KEY.NAME` in `source`.
    """
    flat = flatten(params)
    if not entry.config:
        return flat
    fields = {**config_fields(entry.config), **BUILTIN_PARAMETERS}
    out = {}
    for name, value in flat.items():
        path = f"nodes.{key}.{name}"
        if name not in fields:
            raise ScenarioError(
                f"{source}: {path}: no such parameter of {entry.module}; "
                f"expected one of {sorted(fields)}"
            )
        out[name] = _coerce(source, path, value, fields[name])
    return out


def plan_run(
    scenario: Scenario,
    out_dir: Path,
    mode: str,
    registry: dict[str, NodeEntry] | None = None,
    journal: bool = True,
) -> list[PlannedNode]:
    """The nodes of a run, in start order, with their parameters (files not written yet).

    With `journal` (and a recorder), the nodes journal their `NodeEntry.journaled` topics and the
    recorder merges them (orchestrator/journal.py); without, everything goes through DDS.

    The scenario's `foot_placement` is applied first (`foot_placement.with_foot_placement`).

    Raises:
        ScenarioError: a node key without module, a bad node parameter, or thrown balls with a
            driver other than MuJoCo's.
    """
    reg = NODE_MODULES if registry is None else registry
    scenario = with_foot_placement(scenario)
    source = str(scenario.source or scenario.name)
    if scenario.balls and scenario.driver != "mujoco" and SIM_BRIDGE in scenario.nodes:
        raise ScenarioError(
            f"{source}: disturbances: expected no 'kind: ball' with driver {scenario.driver!r} "
            "(thrown balls are MuJoCo free bodies: driver mujoco)"
        )
    keys = [k for k in (RECORDER, SCENARIO) if k in reg and reg[k].always]
    keys += [k for k, e in reg.items() if e.always and k not in keys]
    keys += [k for k in scenario.nodes if k not in keys and k != SIM_BRIDGE]
    keys += [SIM_BRIDGE] if SIM_BRIDGE in scenario.nodes else []
    recording = RECORDER in keys
    journals = {
        k: reg[k].journaled for k in keys if journal and recording and k in reg and reg[k].journaled
    }
    plan = []
    for key in keys:
        if key not in reg:
            raise ScenarioError(
                f"{source}: nodes.{key}: no such node; expected one of {sorted(reg)}"
            )
        entry = reg[key]
        if key == SIM_BRIDGE and entry.module == DRIVER_MODULES["mujoco"]:
            entry = dataclasses.replace(entry, module=DRIVER_MODULES[scenario.driver])
        user = check_parameters(source, key, entry, scenario.nodes.get(key, {}))
        params = {
            **flatten(scenario_parameters(key, scenario, out_dir, mode, recording, journals)),
            **user,
        }
        plan.append(PlannedNode(key, entry, params, out_dir / "params" / f"{key}.yaml"))
    return share_processes(plan, reg)


def share_processes(plan: list[PlannedNode], registry: dict[str, NodeEntry]) -> list[PlannedNode]:
    """Fold each SHARED_PROCESSES group of `plan` into its first node.

    That node then runs the group's module, the others as its guests.
    """
    groups = shared_processes([p.key for p in plan], registry)
    guests = {k for group in groups for k in group[1:]}
    by_key = {p.key: p for p in plan}
    out = []
    for node in plan:
        group = next((g for g in groups if g[0] == node.key), None)
        if group is not None:
            node = dataclasses.replace(
                node,
                entry=dataclasses.replace(node.entry, module=groups[group]),
                guests=tuple(by_key[k] for k in group[1:]),
            )
        if node.key not in guests:
            out.append(node)
    return out


def write_params_file(node: PlannedNode) -> Path:
    """Write `/KEY: {ros__parameters: {...}}` (ROS 2 params file) and return its path.

    A section per guest too.
    """
    node.params_file.parent.mkdir(parents=True, exist_ok=True)
    sections = {f"/{n.key}": {"ros__parameters": n.params} for n in (node, *node.guests)}
    node.params_file.write_text(yaml.safe_dump(sections, sort_keys=False, width=10_000))
    return node.params_file
