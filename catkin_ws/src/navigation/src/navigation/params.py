"""Build the algorithm's config dataclasses from a parameter dictionary (a node's ~ namespace).

Each dataclass field is read from the key of the same name; missing keys keep
the dataclass default (which config/*.yaml repeats and documents); unknown or
mistyped values raise a ValueError naming the key, so a typo in a YAML file is
caught at start-up instead of being silently ignored.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

T = TypeVar("T")


def config_from_params(cls: type[T], params: dict[str, Any]) -> T:
    """An instance of dataclass `cls` with the fields found in `params`."""
    values = {}
    for field in dataclasses.fields(cls):
        if field.name not in params:
            continue
        value = params[field.name]
        default = getattr(cls, field.name, None)
        if isinstance(default, tuple):
            if not isinstance(value, list | tuple):
                raise ValueError(f"parameter {field.name} must be a list, got {value!r}")
            value = tuple(value)
        elif isinstance(default, bool):
            if not isinstance(value, bool):
                raise ValueError(f"parameter {field.name} must be true or false, got {value!r}")
        elif isinstance(default, int):
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"parameter {field.name} must be an integer, got {value!r}")
        elif isinstance(default, float):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"parameter {field.name} must be a number, got {value!r}")
            value = float(value)
        values[field.name] = value
    return cls(**values)


def unknown_keys(params: dict[str, Any], *classes: type, extra: tuple[str, ...] = ()) -> list[str]:
    """Keys of `params` that no config class (nor `extra`) knows: likely typos."""
    known = set(extra)
    for cls in classes:
        known.update(field.name for field in dataclasses.fields(cls))
    return sorted(key for key in params if key not in known)
