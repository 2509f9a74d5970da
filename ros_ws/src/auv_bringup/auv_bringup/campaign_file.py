"""Campaign files: a Monte-Carlo matrix of runs (pure data, read strictly; no rclpy).

    name: pid_currents                   # plain name: the output folder
    sim_time: 60                         # s per run (optional: each scenario's duration)
    scenarios: [default, ibubble_current]  # scenario names or paths (relative to this file)
    laws: [pid]                          # registered control laws (checked against the registry)
    seeds: [1, 2, 3]
    perturbations:                       # optional; default one 'nominal' run per cell
      - {name: nominal}
      - {name: current_02, current: [0.2, 0.0, 0.0]}          # constant current, map ENU, m/s (replaces the
                                                              # scenario's, as bringup's --current does)
      - {name: soft_surge, params: {controller: {pid.surge.kp: 20.0}}}   # a --params-file's values
    stall_timeout: 30                    # wall s without progress: bringup stops the run as stalled
    run_timeout: 900                     # wall s: a run still going is stopped and recorded as timed out
    engine: batch                        # how each run flies (bringup's --engine): batch (default: the
                                         # workers fly run after run in-process), processes or composed

The matrix is scenarios x laws x seeds x perturbations; `expand` lists it as RunSpec, each with a
stable run id (its folder name). Unknown keys, empty lists, repeated entries and bad names raise
ConfigError naming the file and the field; the law registry and the scenario files are checked by
the caller (python -m auv_bringup.campaign), which has the rest of the graph at hand.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, model_validator

from auv_common.config import ConfigError, file_reference, named_file, packaged_config_dir, read_mapping
from auv_common.schema import FieldError, Section, Text, magnitude, number, validate, vector

CAMPAIGN_DIR = packaged_config_dir(__file__, "auv_bringup", "campaigns")

MAX_RUNS = 100_000
MAX_SEED = 2**32 - 1
_PLAIN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}")
ParamValue = bool | int | float | str | list[bool] | list[int] | list[float] | list[str]


def _nonempty(item) -> object:
    return Annotated[list[item], Field(min_length=1, max_length=MAX_RUNS)]


class PerturbationModel(Section):
    name: Text
    current: vector(magnitude(10.0), 3) | None = None
    params: dict[str, dict[str, ParamValue]] | None = None


class CampaignModel(Section):
    name: Text
    description: str | None = None  # one line for `auv list campaigns`
    sim_time: number(gt=0.0, le=1e6) | None = None
    scenarios: _nonempty(Text)
    laws: _nonempty(Text)
    seeds: _nonempty(Annotated[int, Field(ge=0, le=MAX_SEED)])
    perturbations: _nonempty(PerturbationModel) = [PerturbationModel(name="nominal")]
    stall_timeout: number(gt=0.0, le=86_400.0) = 30.0
    run_timeout: number(gt=0.0, le=1e6) = 3600.0
    engine: Literal["batch", "processes", "composed"] = "batch"

    @model_validator(mode="after")
    def _distinct(self) -> CampaignModel:
        if not _PLAIN.fullmatch(self.name):
            raise FieldError(("name",), f"{self.name!r} is not a plain name (letters, digits, '_', '.', '-')")
        for key, values in (("scenarios", self.scenarios), ("laws", self.laws), ("seeds", self.seeds),
                            ("perturbations", [p.name for p in self.perturbations])):
            for i, value in enumerate(values):
                if value in values[:i]:
                    raise FieldError((key, i), f"repeats {value!r}")
        for i, p in enumerate(self.perturbations):
            if not _PLAIN.fullmatch(p.name):
                raise FieldError(("perturbations", i, "name"), f"{p.name!r} is not a plain name")
        runs = len(self.scenarios) * len(self.laws) * len(self.seeds) * len(self.perturbations)
        if runs > MAX_RUNS:
            raise FieldError(("seeds",), f"the matrix has {runs} runs, more than {MAX_RUNS}")
        return self


@dataclass(frozen=True)
class Perturbation:
    name: str
    current: tuple[float, float, float] | None = None
    params: dict | None = None


@dataclass(frozen=True)
class RunSpec:
    """One cell of the matrix; `run_id` is its folder name in the campaign."""

    scenario: str  # name or absolute path
    law: str
    seed: int
    perturbation: Perturbation

    @property
    def scenario_label(self) -> str:
        return Path(self.scenario).stem if self.scenario.endswith((".yaml", ".yml")) else self.scenario

    @property
    def run_id(self) -> str:
        return f"{self.scenario_label}__{self.law}__{self.perturbation.name}__seed{self.seed}"


@dataclass(frozen=True)
class Campaign:
    name: str
    source: str
    sim_time: float | None
    scenarios: tuple[str, ...]
    laws: tuple[str, ...]
    seeds: tuple[int, ...]
    perturbations: tuple[Perturbation, ...]
    stall_timeout: float
    run_timeout: float
    engine: str = "batch"

    def expand(self) -> list[RunSpec]:
        """Every run, scenario-major (then law, perturbation, seed): the order of the result table."""
        return [RunSpec(s, law, seed, p) for s in self.scenarios for law in self.laws for p in self.perturbations
                for seed in self.seeds]


def campaign_file(name_or_path: str | Path) -> Path:
    """A packaged campaign by name (config/campaigns/<name>.yaml) or a path, the rule every description follows."""
    return named_file(name_or_path, CAMPAIGN_DIR, "campaign")


def load_campaign(name_or_path: str | Path) -> Campaign:
    """Read and validate a campaign file (name or path); ConfigError naming the file and the field otherwise."""
    data, source = read_mapping(campaign_file(name_or_path))
    model = validate(CampaignModel, data, source)
    base = Path(source).resolve().parent
    scenarios = tuple(file_reference(s, base) for s in model.scenarios)
    if len(set(scenarios)) != len(scenarios):
        raise ConfigError(source, "scenarios", "two entries name the same scenario file")
    return Campaign(
        name=model.name, source=source, sim_time=model.sim_time, scenarios=scenarios, laws=tuple(model.laws),
        seeds=tuple(model.seeds),
        perturbations=tuple(Perturbation(p.name, tuple(p.current) if p.current else None,
                                         p.params) for p in model.perturbations),
        stall_timeout=model.stall_timeout, run_timeout=model.run_timeout, engine=model.engine,
    )
