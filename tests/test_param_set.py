"""auv_bringup.param_set's parsing: YAML 1.2 / JSON numbers, integers for doubles, close matches for a typo."""

from __future__ import annotations

import math

import pytest
from rcl_interfaces.msg import ParameterType

from auv_bringup.param_set import convert_for_type, parse_value, unknown_name_reason

pytestmark = pytest.mark.unit


@pytest.mark.parametrize(("text", "value"), [
    ("1e3", 1000.0), ("1e9", 1.0e9), ("1.0e9", 1.0e9), ("-2.5E-3", -2.5e-3), ("+1e+2", 100.0), (".5e1", 5.0),
    ("1.5", 1.5), ("1.0e+9", 1.0e9), ("[1e3, 2.0e-1]", [1000.0, 0.2]),
])
def test_exponent_numbers_are_floats(text: str, value: object) -> None:
    parsed = parse_value(text)
    assert parsed == value
    assert all(isinstance(v, float) for v in (parsed if isinstance(parsed, list) else [parsed]))


@pytest.mark.parametrize(("text", "value"), [
    ("3", 3), ("-7", -7), ("true", True), ("pid", "pid"), ("[T1, T2]", ["T1", "T2"]), ("e3", "e3"),
    ("1e", "1e"), ("'1e3'", "1e3"),
])
def test_other_values_keep_their_yaml_type(text: str, value: object) -> None:
    parsed = parse_value(text)
    assert parsed == value and type(parsed) is type(value)


def test_nan_and_inf_still_parse() -> None:
    assert math.isnan(parse_value(".nan")) and parse_value("-.inf") == -math.inf


def test_an_integer_for_a_double_parameter_is_sent_as_a_float() -> None:
    assert type(convert_for_type(5, ParameterType.PARAMETER_DOUBLE)) is float
    assert convert_for_type([1, 2.5], ParameterType.PARAMETER_DOUBLE_ARRAY) == [1.0, 2.5]
    assert all(type(v) is float for v in convert_for_type([1, 2], ParameterType.PARAMETER_DOUBLE_ARRAY))
    assert type(convert_for_type(5, ParameterType.PARAMETER_INTEGER)) is int
    assert convert_for_type(True, ParameterType.PARAMETER_DOUBLE) is True  # a bool is not a number here
    assert convert_for_type("x", ParameterType.PARAMETER_DOUBLE) == "x"  # the node refuses it, with its reason


def test_an_unknown_name_is_answered_with_close_matches() -> None:
    declared = ["pid.surge.kp", "pid.surge.ki", "pid.sway.kp", "controller", "control_rate"]
    reason = unknown_name_reason("pid.surge.kpp", declared)
    assert "'pid.surge.kpp' is not a parameter" in reason and "did you mean pid.surge.kp" in reason
    assert "did you mean" not in unknown_name_reason("zzz", declared)
    assert "5 parameters" in unknown_name_reason("zzz", declared)
