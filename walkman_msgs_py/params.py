"""Frozen config dataclass <-> ROS parameters: declare every field, read back, validate (STYLE P5).

Fields of type float/int/bool/str map to scalar parameters, tuples to arrays, nested dataclasses to
dotted names (`mpc.horizon`). The dataclass default is the parameter default: no second copy.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import TYPE_CHECKING, Any, TypeVar

from rcl_interfaces.msg import (  # type: ignore[import-untyped]  # the ROS wheel: no py.typed
    ParameterDescriptor,
    ParameterType,
)
from rclpy.parameter import Parameter

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

C = TypeVar("C", bound="DataclassInstance")

_SCALAR = {
    float: ParameterType.PARAMETER_DOUBLE,
    int: ParameterType.PARAMETER_INTEGER,
    bool: ParameterType.PARAMETER_BOOL,
    str: ParameterType.PARAMETER_STRING,
}
_TYPED = {
    float: Parameter.Type.DOUBLE_ARRAY,
    int: Parameter.Type.INTEGER_ARRAY,
    bool: Parameter.Type.BOOL_ARRAY,
    str: Parameter.Type.STRING_ARRAY,
}
_ARRAY = {
    float: ParameterType.PARAMETER_DOUBLE_ARRAY,
    int: ParameterType.PARAMETER_INTEGER_ARRAY,
    bool: ParameterType.PARAMETER_BOOL_ARRAY,
    str: ParameterType.PARAMETER_STRING_ARRAY,
}


def _parameter_type(hint: Any) -> tuple[int, type | None]:
    """ROS parameter type of a field hint and, for tuples, the element type."""
    if hint in _SCALAR:
        return _SCALAR[hint], None
    if typing.get_origin(hint) is tuple:
        args = [a for a in typing.get_args(hint) if a is not Ellipsis]
        elem = args[0] if args else float
        return _ARRAY[elem], elem
    raise TypeError(f"config field type {hint!r} has no ROS parameter mapping")


def declare_config(node: Any, cls: type[C], prefix: str = "", defaults: Any | None = None) -> C:
    """Declare one ROS parameter per field of `cls` (defaults from the dataclass) and build it.

    Args:
        node: an rclpy Node.
        cls: a (frozen) dataclass whose fields have defaults.
        prefix: parameter name prefix ('' or 'name.').
        defaults: an instance of `cls` whose values are the defaults (nested configs built by a
            `default_factory` keep their own values this way); None: the class defaults.

    Returns:
        An instance of `cls` from the parameter values; its `__post_init__` validates them.
    """
    hints = typing.get_type_hints(cls)
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        name = prefix + f.name
        hint = hints[f.name]
        if defaults is not None:
            default = getattr(defaults, f.name)
        elif f.default is not dataclasses.MISSING:
            default = f.default
        else:
            default = f.default_factory()  # type: ignore[operator]  # not MISSING: config defaults
        if isinstance(hint, type) and dataclasses.is_dataclass(hint):
            values[f.name] = declare_config(node, hint, name + ".", default)
            continue
        ptype, elem = _parameter_type(hint)
        if elem is float:
            default = [float(x) for x in default]
        elif elem is not None:
            default = list(default)
        elif hint is float:
            default = float(default)
        descriptor = ParameterDescriptor(type=ptype, description=f.metadata.get("doc", ""))
        if elem is not None and not default:  # typed by hand: rclpy would type [] a byte array
            value = node.declare_parameter(name, _TYPED[elem], descriptor).value or []
        else:
            value = node.declare_parameter(name, default, descriptor).value
        values[f.name] = tuple(value) if elem is not None else value
    return cls(**values)


def config_to_parameters(config: Any, prefix: str = "") -> dict[str, Any]:
    """Flatten a config dataclass into {dotted name: value} (for params files and tests)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if dataclasses.is_dataclass(value):
            out.update(config_to_parameters(value, prefix + f.name + "."))
        else:
            out[prefix + f.name] = list(value) if isinstance(value, tuple) else value
    return out
