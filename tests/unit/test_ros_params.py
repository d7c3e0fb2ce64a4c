"""The typed parameter loader (erazem_ros.params): fills a dataclass from a ~ dict, or names the bad key."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import pytest

from erazem_ros.params import ParameterError, load_config, unknown_keys


@dataclass(frozen=True)
class Settings:
    topic: str  # no default: the YAML must set it
    rate_hz: float = 10.0
    retries: int = 3
    enabled: bool = True
    weights: tuple[float, ...] = (1.0, 2.0)
    limit_m: float | None = None
    mode: Literal["exact", "approximate"] = "exact"
    extra: dict | None = None


def test_fills_the_fields_found_and_keeps_the_defaults_of_the_rest():
    settings = load_config(Settings, {"topic": "/scan", "retries": 5, "weights": [3, 4.5]})
    assert settings == Settings(topic="/scan", retries=5, weights=(3.0, 4.5))
    assert isinstance(settings.weights, tuple) and isinstance(settings.weights[0], float)


def test_an_integer_is_accepted_as_a_number_and_becomes_a_float():
    settings = load_config(Settings, {"topic": "t", "rate_hz": 2})
    assert settings.rate_hz == 2.0 and isinstance(settings.rate_hz, float)


def test_optional_fields_take_none_or_their_type():
    assert load_config(Settings, {"topic": "t", "limit_m": None}).limit_m is None
    assert load_config(Settings, {"topic": "t", "limit_m": 3}).limit_m == 3.0
    with pytest.raises(ParameterError, match=r"~limit_m must be a number, got 'far'"):
        load_config(Settings, {"topic": "t", "limit_m": "far"})


@pytest.mark.parametrize(
    ("key", "value", "expected"),
    [
        ("rate_hz", "fast", "~rate_hz must be a number"),
        ("rate_hz", True, "~rate_hz must be a number"),
        ("retries", 2.5, "~retries must be an integer"),
        ("retries", False, "~retries must be an integer"),
        ("enabled", 1, "~enabled must be true or false"),
        ("topic", 5, "~topic must be a string"),
        ("weights", 1.0, "~weights must be a list"),
        ("weights", [1.0, "x"], r"~weights\[1\] must be a number"),
        ("mode", "loose", "~mode must be one of 'exact', 'approximate'"),
        ("extra", [1], "~extra must be a mapping"),
    ],
)
def test_a_wrong_type_names_the_parameter_and_the_type_it_needs(key, value, expected):
    with pytest.raises(ParameterError, match=expected):
        load_config(Settings, {"topic": "t", key: value})


def test_a_field_without_default_must_be_set():
    with pytest.raises(ParameterError, match=r"~topic \(a string\) is not set"):
        load_config(Settings, {"rate_hz": 1.0})


def test_the_parameters_must_be_a_mapping():
    with pytest.raises(ParameterError, match="must be a mapping"):
        load_config(Settings, ["topic"])


def test_a_parameter_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)


def test_unknown_keys_lists_what_no_class_nor_extra_knows():
    params = {"topic": "t", "rate_hz": 1.0, "rate": 2.0, "arm": {}, "zeta": 1}
    assert unknown_keys(params, Settings, extra=("arm",)) == ["rate", "zeta"]
