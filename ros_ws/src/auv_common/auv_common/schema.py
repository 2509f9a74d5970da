"""Declarative file schemas: the pydantic base model, number types and the one error converter.

Every description file (vehicle, mission, scenario) is a tree of `Section` models: unknown keys
are refused (extra='forbid'), NaN and inf are refused (allow_inf_nan=False), types are strict (a
string or a bool where a number is expected is an error; an int is accepted for a float) and
ranges are Field constraints, so they appear in the exported JSON Schema. Physical checks that
span fields are model validators; they raise `FieldError` naming the field below the model.

`validate()` turns the first pydantic error into the project's one-line
`ConfigError("file: field 'a.b[1].c': problem")`. Pure module: no rclpy.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, TypeVar, get_args

from pydantic import BaseModel, ConfigDict, Field, StringConstraints, ValidationError

from auv_common.config import MAX_MAGNITUDE, ConfigError

M = TypeVar("M", bound=BaseModel)

Text = Annotated[str, StringConstraints(min_length=1)]


class Section(BaseModel):
    """One mapping of a description file: strict, closed, finite."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


def number(
    *, ge: float | None = None, le: float | None = None, gt: float | None = None, lt: float | None = None
) -> Any:
    """A finite float type with bounds; an unbounded side is capped at +-MAX_MAGNITUDE (1e12)."""
    lower = {"gt": gt} if gt is not None else {"ge": -MAX_MAGNITUDE if ge is None else ge}
    upper = {"lt": lt} if lt is not None else {"le": MAX_MAGNITUDE if le is None else le}
    return Annotated[float, Field(**lower, **upper)]


def magnitude(limit: float) -> Any:
    """A finite float with |value| <= limit."""
    return number(ge=-limit, le=limit)


def vector(item: Any, length: int | None = None, max_length: int | None = None) -> Any:
    """A list of `item` of exactly `length` entries (or at most max_length)."""
    if length is not None:
        return Annotated[list[item], Field(min_length=length, max_length=length)]
    return Annotated[list[item], Field(max_length=max_length)]


Number = number()


class GeodeticOriginModel(Section):
    """WGS-84 latitude and longitude (deg) of the map origin; only used to print lat/lon."""

    latitude: number(ge=-90.0, le=90.0)
    longitude: number(ge=-180.0, le=180.0)


class FieldError(ValueError):
    """A validator's complaint about a field below the model it runs on (loc: keys and list indices)."""

    def __init__(self, loc: tuple[str | int, ...], problem: str) -> None:
        super().__init__(problem)
        self.loc = loc
        self.problem = problem


def render_loc(loc: tuple[str | int, ...]) -> str:
    """('a', 'b', 1, 'c') -> 'a.b[1].c'."""
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "<root>"


def _real_loc(loc: tuple[str | int, ...], data: Any) -> tuple[str | int, ...]:
    """loc without pydantic's union tags: keep what exists in the raw data, plus a final missing key."""
    out: list[str | int] = []
    node = data
    for i, part in enumerate(loc):
        present = part in node if isinstance(node, Mapping) else (
            isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node))
        if present:
            node = node[part]
        elif isinstance(node, Mapping) and i == len(loc) - 1:
            pass  # a missing key
        else:
            continue  # a union member's tag ('gauss_markov', 'sinusoid', ...): not in the file
        out.append(part)
    return tuple(out)


def _problem(error: Any) -> tuple[tuple[str | int, ...], str]:
    kind, msg, ctx = error["type"], error["msg"], error.get("ctx") or {}
    cause = ctx.get("error")
    if isinstance(cause, FieldError):
        return cause.loc, cause.problem
    if kind == "missing":
        return (), "is missing"
    if kind == "extra_forbidden":
        return (), "unknown field"
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        key = str(ctx.get("discriminator", "")).strip("'")
        if kind == "union_tag_not_found":
            return (key,), "is missing"
        return (key,), f"must be one of {ctx.get('expected_tags')}, got {ctx.get('tag')!r}"
    if kind == "value_error":
        return (), str(cause) if cause is not None else msg.removeprefix("Value error, ")
    text = _SHORT.get(kind)
    if text is None:
        text = msg[0].lower() + msg[1:]
    elif kind in ("too_short", "too_long"):
        return (), text.format(**ctx)
    else:
        text = text.format(**{k: f"{v:g}" if isinstance(v, float) else v for k, v in ctx.items()})
    value = error.get("input")
    if isinstance(value, float):
        text += f", got {value:g}"
    elif isinstance(value, bool | int | str) or value is None:
        text += f", got {value!r}"
    elif isinstance(value, list | tuple | Mapping):
        text += f", got a {type(value).__name__}"
    return (), text


# pydantic error type -> the project's short wording ("must be > 0, got -3")
_SHORT = {
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be >= {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be <= {le}",
    "finite_number": "must be finite",
    "float_type": "must be a number",
    "int_type": "must be an integer",
    "string_type": "must be a string",
    "string_too_short": "must be a non-empty string",
    "bool_type": "must be true or false",
    "list_type": "must be a list",
    "dict_type": "must be a mapping",
    "model_type": "must be a mapping",
    "model_attributes_type": "must be a mapping",
    "literal_error": "must be one of {expected}",
    "too_short": "must have at least {min_length} entries, got {actual_length}",
    "too_long": "must have at most {max_length} entries, got {actual_length}",
}


def _models(annotation: Any) -> list[type[BaseModel]]:
    """The models an annotation can hold (through Annotated, unions, lists, dicts)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in get_args(annotation) for m in _models(arg)]


def _allowed_keys(model: type[BaseModel], loc: tuple[str | int, ...], data: Any) -> list[str]:
    """The keys the mapping at loc (a real location in data) may have; [] if it cannot be told."""
    candidates: list[type[BaseModel]] = [model]
    node = data
    for part in loc:
        node = node[part]
        if isinstance(part, str):
            candidates = [m for c in candidates if part in c.model_fields
                          for m in _models(c.model_fields[part].annotation)]
        if not candidates:
            return []
    keys = set(node) if isinstance(node, Mapping) else set()
    best = max(candidates, key=lambda m: len(keys & set(m.model_fields)))  # a union: the member that fits
    return sorted(best.model_fields)


def config_error(
    exc: ValidationError, source: str, data: Any, model: type[BaseModel] | None = None
) -> ConfigError:
    """The first pydantic error as ConfigError(source, 'a.b[1].c', short problem).

    An unknown key comes first: a typo ("quadratic_dampng") also makes its intended key missing,
    and the typo is what the user has to fix.
    """
    errors = exc.errors(include_url=False)
    error = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    extra, problem = _problem(error)
    loc = _real_loc(tuple(error["loc"]) + extra, data)
    if error["type"] == "extra_forbidden" and model is not None:
        allowed = _allowed_keys(model, loc[:-1], data)
        problem += f" (allowed: {allowed})" if allowed else ""
    return ConfigError(source, render_loc(loc), problem)


def validate(model: type[M], data: Any, source: str, context: Mapping[str, Any] | None = None) -> M:
    """data validated as `model`, or the one-line ConfigError naming source and field."""
    try:
        return model.model_validate(data, context=dict(context or {}))
    except ValidationError as exc:
        raise config_error(exc, source, data, model) from None


def json_schema(model: type[BaseModel], title: str) -> dict[str, Any]:
    """The model's JSON Schema (draft 2020-12) with a title and $schema, as shipped in schemas/."""
    schema = model.model_json_schema()
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", **schema, "title": title}


# The `sensors:` block is read (and checked, field by field) by the simulator's sensor models.
SENSORS_DESCRIPTION = (
    "Sensor suite, checked by auv_dynamics.sensors: imu, dvl (bottom track), dvl_water (the DVL's water track: "
    "velocity through the water, its own rate/noise/min_altitude/max_altitude/dropout; enables the estimator's "
    "current states), pressure, usbl, gps; each {rate (Hz), noise, ...}."
)
