"""'name@seconds' lists: how parameters carry events at sim times (thruster failure reports,
scheduled law swaps, mission commands), parsed and written in one place.

Seconds are exact decimal text (auv_common.stamps.ns_from_text), so a schedule round-trips
through a params file without a float rounding its stamp off the control grid.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from auv_common.stamps import ns_from_text, ns_to_text

SECONDS_PATTERN = r"[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?"  # the decimal seconds of an entry (>= 0)


def timed_entry_pattern(name_pattern: str) -> str:
    """The full-match pattern of one 'name@seconds' entry whose name matches `name_pattern` (a ParamSpec
    pattern, a schema's): the one spelling of the entry's syntax."""
    return f"{name_pattern}@{SECONDS_PATTERN}"


# a scheduled law swap 'law@seconds': the scenario's control.law_schedule and the controller's law_schedule
LAW_SCHEDULE_PATTERN = timed_entry_pattern(r"[a-z_0-9]+")


def parse_timed_entries(entries: Iterable[str], parameter: str, name_ok: Callable[[str], bool],
                        expected: str) -> list[tuple[int, str]]:
    """['T3@30.5', ...] -> [(sim time ns, name)] in time order (then name).

    name_ok says whether a name is allowed; `expected` completes the error "is not <expected>".
    A bad entry raises ValueError naming the parameter and the entry.
    """
    out = []
    for entry in entries:
        name, sep, when = str(entry).partition("@")
        if not sep or not name_ok(name):
            raise ValueError(f"parameter '{parameter}': entry {entry!r} is not {expected}")
        try:
            t_ns = ns_from_text(when)
        except ValueError as exc:
            raise ValueError(f"parameter '{parameter}': entry {entry!r}: {exc}") from None
        if t_ns < 0:
            raise ValueError(f"parameter '{parameter}': entry {entry!r}: the time must be >= 0 s")
        out.append((t_ns, name))
    return sorted(out)


def timed_entries_parameter(entries: Iterable[tuple[int, str]]) -> list[str]:
    """Inverse of parse_timed_entries: [(t_ns, name)] -> ['name@seconds'] (exact decimal seconds)."""
    return [f"{name}@{ns_to_text(t_ns)}" for t_ns, name in sorted(entries)]
