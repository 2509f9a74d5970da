"""What a reproduce case is: the flights it needs, and the figures it measures from them.

A case (`Case`) names its runs (a scenario, optionally a law, flown through the graph) and a function
that turns the runs' `Flight`s into `Measure`s (one published figure each: the value measured from
the bag beside the published one and its tolerance) and a `Plot`. A case that the graph cannot fly
today has no runs and says why (`not_flown`), and its row says so; it never passes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Run:
    """One flight: a scenario (name or path), and the law when not the scenario's."""

    key: str
    scenario: str
    controller: str | None = None
    sim_time: float | None = None  # s, when not the scenario's duration (a shipped scenario flown shorter)


@dataclass
class Measure:
    """One figure: measured from the bag, set beside the published value and checked against its tolerance."""

    quantity: str
    value: float  # what is checked (NaN: could not be measured)
    published: str  # the published value, as the seed/notes give it
    tolerance: str  # how close counts, in words
    check: Callable[[float], bool]
    shown: str = ""  # the measured value as printed (default: value with the unit)
    unit: str = ""
    why: str = ""  # the cause found when it misses (or a note on what differs from the paper)

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.value) and self.check(self.value))

    def text(self) -> str:
        return self.shown or (f"{self.value:.4g} {self.unit}".strip() if math.isfinite(self.value) else "n/a")


def within(reference: float, rel: float | None = None, abs_: float | None = None) -> Callable[[float], bool]:
    tol = abs_ if abs_ is not None else abs(reference) * float(rel)
    return lambda v: abs(v - reference) <= tol


def below(limit: float) -> Callable[[float], bool]:
    return lambda v: v < limit


def above(limit: float) -> Callable[[float], bool]:
    return lambda v: v > limit


@dataclass
class Plot:
    """One figure of the page: our curves from the bags, the paper's where the notes give values."""

    title: str
    xlabel: str
    ylabel: str
    series: list[tuple[str, list, list]] = field(default_factory=list)  # (label, x, y): ours
    paper: list[tuple[str, list, list]] = field(default_factory=list)  # (label, x, y): the published curve
    hlines: list[tuple[str, float]] = field(default_factory=list)  # published levels
    vlines: list[tuple[str, float]] = field(default_factory=list)  # published times
    equal_axes: bool = False


@dataclass(frozen=True)
class Case:
    """A seed result flown through the graph (or, with `not_flown`, why it cannot be yet)."""

    id: str
    title: str
    source: str  # where the published value is: seed document and notes section
    runs: tuple[Run, ...] = ()
    evaluate: Callable[[dict], tuple[list[Measure], list[Plot]]] | None = None
    not_flown: tuple[tuple[str, str, str], ...] = ()  # (quantity, published, why) rows the graph cannot fly
    partial: bool = False  # its runs are independent figures: CASE:RUN flies and measures only those runs

    def with_runs(self, keys: list[str]) -> Case:
        """This case restricted to the runs `keys` (CASE:RUN on the command line); only a `partial` case."""
        known = [r.key for r in self.runs]
        unknown = [k for k in keys if k not in known]
        if unknown:
            raise ValueError(f"case {self.id} has no run {', '.join(repr(k) for k in unknown)}; "
                             f"its runs: {', '.join(known)}")
        if not self.partial:
            raise ValueError(f"case {self.id}: its figures need every run ({', '.join(known)}); give {self.id} alone")
        return dataclasses.replace(self, runs=tuple(r for r in self.runs if r.key in keys), not_flown=())
