"""Common frame of the model-based ROV laws: parameters, nominal model, limits, safe inputs, bumpless start.

A subclass gives `_DEFAULTS`/`_SPECS` (its own parameters; the nominal-model scales and the
wrench limits are added here) and `_wrench(state, ref, dt)`, the unclipped body wrench. This
class checks the inputs, clips to the limits, drops locked DOFs and keeps `last_wrench`.

Bumpless start (`initialize(state, ref, last_wrench)`): a law with memory seeds it in
`_seed(raw, target)` so that its first wrench equals `last_wrench`; the default for a memoryless
law (ROC) is an offset `last_wrench − raw` that fades out with time constant `bumpless.fade_time`
(the classic bumpless-transfer offset): the first wrench equals the last one, and after a few
fade times the law flies unmodified.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.parameters import ParamSpec
from auv_control.laws.base import InvalidControlParamsError, resolve_params, vehicle_defaults
from auv_control.laws.model import (
    MAX_DT,
    NominalModel,
    input_finite,
    jacobian,
    limit_specs,
    nominal_specs,
    require_fossen,
    resolve_limits,
    state_eta,
)

__all__ = ["ModelBasedLaw"]

FADE_SPEC = ParamSpec("bumpless.fade_time", 2.0, "After a live swap: time constant (s) of the fading offset that "
                      "makes the first wrench equal the last one (laws without memory to seed).",
                      minimum=0.0, maximum=600.0)


class ModelBasedLaw:
    """Base of tdc, roc, robust_filter and nn_backstepping (see the module docstring)."""

    name: ClassVar[str] = ""
    _SPECS: ClassVar[tuple[ParamSpec, ...]] = ()
    # {vehicle name: {parameter: value}}: tuned defaults per vehicle over the documented ones (laws/base.py)
    VEHICLE_DEFAULTS: ClassVar[dict[str, dict[str, float]]] = {}

    def __init__(self, params: Mapping[str, Any] | None = None, vehicle: Any = None) -> None:
        specs = self.parameter_specs()
        defaults = {s.name: s.default for s in specs} | vehicle_defaults(self.VEHICLE_DEFAULTS, vehicle)
        p = resolve_params(self.name, defaults, params)
        for spec in specs:
            problem = spec.check(p[spec.name])
            if problem is not None:
                raise InvalidControlParamsError(f"control law '{self.name}': parameter '{spec.name}': {problem}")
        self.params = p
        self.vehicle = require_fossen(self.name, vehicle)
        self.model = NominalModel(self.vehicle, p["nominal.mass_scale"], p["nominal.damping_scale"],
                                  p["nominal.restoring_scale"])
        self.lo, self.hi = resolve_limits(p, self.vehicle)
        self.locked = list(self.vehicle.locked_dofs)
        self.last_wrench = np.zeros(6)
        self.last_input_valid = True
        self._pending_seed: np.ndarray | None = None
        self._offset = np.zeros(6)
        self._offset_age = 0.0
        self._setup(p)

    # ------------------------------------------------------------------ subclass hooks

    def _setup(self, p: Mapping[str, float]) -> None:
        """Read the law's own parameters (called once from __init__)."""

    def _reset_state(self) -> None:
        """Forget the law's own memory."""

    def _wrench(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        """This step's unclipped wrench from the law's memory; must not change the memory (see _after)."""
        raise NotImplementedError

    def _after(self, applied: np.ndarray, commanded: np.ndarray, dt: float) -> None:
        """Told what was really sent (clipped) after each step: anti-windup, delayed samples."""

    def _seed(self, raw: np.ndarray, target: np.ndarray) -> bool:
        """Shift the memory so that this step's output (`raw`, already computed) becomes `target` and
        `_after` commits consistently; True if done, False to use the fading offset instead."""
        return False

    # ------------------------------------------------------------------ interface

    @classmethod
    def default_params(cls) -> dict[str, float]:
        return {s.name: s.default for s in cls.parameter_specs()}

    @classmethod
    def parameter_specs(cls) -> list[ParamSpec]:
        return [*cls._SPECS, *nominal_specs(), *limit_specs(), FADE_SPEC]

    def reset(self) -> None:
        self._reset_state()
        self.last_wrench = np.zeros(6)
        self._pending_seed = None
        self._offset = np.zeros(6)

    def initialize(self, state: NavState, ref: Reference, last_wrench: np.ndarray) -> None:
        """Bumpless start: the next compute() answers `last_wrench` (clipped to this law's limits)."""
        del state, ref  # the seed is solved on the next step's own inputs
        self.reset()
        self._pending_seed = np.clip(np.asarray(last_wrench, dtype=float), self.lo, self.hi)

    def compute(self, state: NavState, ref: Reference, dt: float) -> np.ndarray:
        """Body wrench FRD [X, Y, Z, K, M, N] within the limits; zero (state kept) on a non-finite input."""
        self.last_input_valid = input_finite(state, ref, dt)
        if not self.last_input_valid:
            return np.zeros(6)
        dt = min(float(dt), MAX_DT)
        raw = self._finish(self._wrench(state, ref, dt))
        if self._pending_seed is not None:
            target, self._pending_seed = self._pending_seed, None
            if self._seed(raw, target):
                raw = target.copy()
            else:
                self._offset, self._offset_age = target - raw, 0.0
        fade = self.params["bumpless.fade_time"]
        if np.any(self._offset):
            weight = math.exp(-self._offset_age / fade) if fade > 0.0 else 0.0
            raw = raw + weight * self._offset
            self._offset_age += dt
            if weight < 1e-9:
                self._offset = np.zeros(6)
        tau = np.clip(raw, self.lo, self.hi)
        self._after(tau, raw, dt)
        self.last_wrench = tau
        return tau

    def _kinematics(self, state: NavState):
        """η, Euler angles, ν (locked DOFs zeroed), J(η) with its rotation block R, and η̇ = J ν."""
        eta, euler = state_eta(state)
        nu = np.asarray(state.velocity_body, dtype=float).copy()
        nu[self.locked] = 0.0
        J, R = jacobian(euler)
        return eta, euler, nu, J, R, J @ nu

    def _finish(self, tau: np.ndarray) -> np.ndarray:
        tau = np.asarray(tau, dtype=float).copy()
        tau[self.locked] = 0.0
        return tau


def gains(p: Mapping[str, float], prefix: str) -> np.ndarray:
    """[x, y, z, roll, pitch, yaw] gains named `<prefix>.<axis>`."""
    return np.array([p[f"{prefix}.{axis}"] for axis in AXES])


AXES = ("x", "y", "z", "roll", "pitch", "yaw")


def gain_specs(prefix: str, values: tuple[float, ...], text: str, maximum: float) -> list[ParamSpec]:
    return [ParamSpec(f"{prefix}.{axis}", float(v), f"{text} ({axis}).", minimum=0.0, maximum=maximum)
            for axis, v in zip(AXES, values, strict=True)]

