"""The one typed parameter loader: a config dataclass filled from a node's ~ namespace.

Every node reads `rospy.get_param("~")` once and passes the dict here (unit tests
pass their own dict, no master needed). Each dataclass field is read from the key
of the same name and checked against the field's type hint; a missing key keeps
the dataclass default (config/*.yaml repeats and documents it), a field without a
default must be set; a wrong type raises a ParameterError naming the parameter and
the type it needs, so a typo in a YAML file stops the node at start-up instead of
being silently ignored. `unknown_keys` lists keys no config class knows, for the
node to warn about.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any, TypeVar

T = TypeVar("T")
MISSING = object()


class ParameterError(ValueError):
    """A parameter is missing or of the wrong type; the message names it and what it needs."""


def _type_name(hint: Any) -> str:
    names = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
    if hint in names:
        return names[hint]
    origin = typing.get_origin(hint)
    if origin is tuple or origin is list:
        return "a list"
    if origin is dict or hint is dict:
        return "a mapping"
    return getattr(hint, "__name__", str(hint))


def _converted(name: str, hint: Any, value: Any) -> Any:
    """`value` as the field type `hint` wants it (int -> float, list -> tuple), or ParameterError."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        options = [arg for arg in args if arg is not type(None)]
        if len(options) == 1:
            return _converted(name, options[0], value)
        return value
    wrong = False
    if hint is bool:
        wrong = not isinstance(value, bool)
    elif hint is int:
        wrong = isinstance(value, bool) or not isinstance(value, int)
    elif hint is float:
        wrong = isinstance(value, bool) or not isinstance(value, int | float)
        value = value if wrong else float(value)
    elif hint is str:
        wrong = not isinstance(value, str)
    elif origin is tuple or origin is list:
        wrong = not isinstance(value, list | tuple)
        if not wrong:
            item = args[0] if args and (len(args) == 2 and args[1] is Ellipsis or origin is list) else None
            items = [_converted(f"{name}[{i}]", item, v) if item else v for i, v in enumerate(value)]
            value = tuple(items) if origin is tuple else items
    elif origin is dict or hint is dict:
        wrong = not isinstance(value, dict)
    elif origin is typing.Literal and value not in args:
        raise ParameterError(f"parameter ~{name} must be one of {', '.join(map(repr, args))}, got {value!r}")
    if wrong:
        raise ParameterError(f"parameter ~{name} must be {_type_name(hint)}, got {value!r}")
    return value


def load_config(cls: type[T], params: dict[str, Any]) -> T:
    """An instance of dataclass `cls` with its fields read (and type-checked) from `params`."""
    if not isinstance(params, dict):
        raise ParameterError(f"parameters for {cls.__name__} must be a mapping, got {params!r}")
    hints = typing.get_type_hints(cls)
    values = {}
    for field in dataclasses.fields(cls):
        if not field.init:
            continue
        value = params.get(field.name, MISSING)
        if value is MISSING:
            if field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
                raise ParameterError(f"parameter ~{field.name} ({_type_name(hints[field.name])}) is not set")
            continue
        values[field.name] = _converted(field.name, hints[field.name], value)
    return cls(**values)


def load_configs(params: dict[str, Any], *classes: type) -> tuple:
    """`load_config` of each class in turn, from the same `params` (a node with several configs)."""
    return tuple(load_config(cls, params) for cls in classes)


def unknown_keys(params: dict[str, Any], *classes: type, extra: tuple[str, ...] = ()) -> list[str]:
    """Keys of `params` that no config class (nor `extra`) knows: likely typos, for a warning."""
    known = set(extra)
    for cls in classes:
        known.update(field.name for field in dataclasses.fields(cls))
    return sorted(key for key in params if key not in known)
