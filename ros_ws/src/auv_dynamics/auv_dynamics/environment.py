"""Water around the vehicle: ocean currents (NED velocity as a function of time) and extra wrenches.

The dynamics only needs v_c(t) in NED; any model with a `velocity(t)` method plugs into the
simulator without touching the core. Random models are realised on their own integer time grid
from their own seeded generator, so a run reproduces bit for bit and its current does not change
when the physics or control rate does.

A disturbance wrench is data (a constant plus sinusoids per axis), never an evaluated string:
scenario files stay pure data and cannot run code.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from auv_common.rotations import rotation_matrix

# Tolerance of the grid-index computation t/dt: must not miss an integer it equals exactly.
_GRID_EPS = 1e-9
_BLOCK = 1024  # the series is generated and stored in fixed blocks: never dependent on the access pattern
DISTURBANCE_FRAMES = ("ned", "body")


@runtime_checkable
class CurrentModel(Protocol):
    """Anything that gives the current velocity [vN, vE, vD] (m/s) at time t (s)."""

    def velocity(self, t: float) -> np.ndarray: ...


class ConstantCurrent:
    """Uniform, irrotational current constant in NED (the case the Fossen model handles exactly)."""

    def __init__(self, velocity_ned: np.ndarray | list[float] | tuple[float, ...] = (0.0, 0.0, 0.0)) -> None:
        v = np.array(velocity_ned, dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"current velocity must be 3 finite numbers [vN, vE, vD], got {velocity_ned!r}")
        v.flags.writeable = False
        self.velocity_ned = v

    def velocity(self, t: float) -> np.ndarray:
        """v_c in NED (m/s); independent of t."""
        return self.velocity_ned.copy()

    def __repr__(self) -> str:
        return f"ConstantCurrent({self.velocity_ned.tolist()})"


# ------------------------------------------------------------------------------ Gauss–Markov current


@dataclass(frozen=True)
class GaussMarkovProcess:
    """First-order Gauss–Markov process ẋ = −(x − mean)/T + noise·w(t), w unit white noise.

    noise is the white-noise intensity (units of x per √s); the stationary standard deviation is
    noise·√(T/2). Hard bounds REFLECT the process back inside [minimum, maximum] (a clamp would
    pile probability onto the bound and stall the process there). initial defaults to the mean.
    """

    mean: float
    time_constant: float
    noise: float
    minimum: float = -math.inf
    maximum: float = math.inf
    initial: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mean) and math.isfinite(self.noise) and self.noise >= 0.0):
            raise ValueError(f"mean must be finite and noise finite >= 0, got {self.mean!r}, {self.noise!r}")
        if not (math.isfinite(self.time_constant) and self.time_constant > 0.0):
            raise ValueError(f"time_constant must be finite and > 0, got {self.time_constant!r}")
        if not self.minimum < self.maximum:
            raise ValueError(f"bounds must satisfy minimum < maximum, got [{self.minimum}, {self.maximum}]")
        if not self.minimum <= self.start <= self.maximum:
            raise ValueError(f"initial value {self.start} lies outside [{self.minimum}, {self.maximum}]")

    @property
    def start(self) -> float:
        return self.mean if self.initial is None else float(self.initial)

    @property
    def stationary_std(self) -> float:
        """√(noise² T / 2): the spread of the unbounded process once it has forgotten its start."""
        return self.noise * math.sqrt(0.5 * self.time_constant)

    def coefficients(self, dt: float) -> tuple[float, float]:
        """(φ, s) of the exact discretisation x⁺ = mean + φ (x − mean) + s ξ, ξ ~ N(0, 1), for any dt."""
        phi = math.exp(-dt / self.time_constant)
        return phi, self.stationary_std * math.sqrt(1.0 - phi * phi)

    def reflect(self, x: float) -> float:
        """x folded back into [minimum, maximum] (mirror at each bound, as often as needed)."""
        lo, hi = self.minimum, self.maximum
        if lo <= x <= hi:
            return x
        if math.isinf(lo) or math.isinf(hi):
            return 2.0 * lo - x if x < lo else 2.0 * hi - x
        width = hi - lo
        y = math.fmod(x - lo, 2.0 * width)
        y = y + 2.0 * width if y < 0.0 else y
        return lo + (y if y <= width else 2.0 * width - y)


@dataclass(frozen=True)
class GaussMarkovCurrentConfig:
    """Horizontal speed (m/s), direction (rad, compass: clockwise from north, the way the water flows
    toward) and optional vertical velocity (m/s, positive DOWN, NED) as Gauss–Markov processes on a
    grid of period dt (s); velocity(t) interpolates linearly between grid points.
    """

    speed: GaussMarkovProcess
    direction: GaussMarkovProcess
    vertical: GaussMarkovProcess | None = None
    dt: float = 0.1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.dt) and self.dt > 0.0):
            raise ValueError(f"dt must be finite and > 0, got {self.dt!r}")
        if self.speed.minimum < 0.0:
            raise ValueError(f"speed.minimum must be >= 0 (a speed, not a velocity), got {self.speed.minimum}")


def current_rng(seed: int) -> np.random.Generator:
    """The current's own generator: SeedSequence([seed, crc32("current")]), independent of every sensor."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), zlib.crc32(b"current")]))


class GaussMarkovCurrent:
    """A seeded realisation of a Gauss–Markov current; the value at grid index k depends only on (seed, k).

    The grid index of t is floor(t/dt) computed from t itself (never by adding dt), so calling with
    t = n·physics_dt gives the same series at any physics rate. Queries may go back in time: the
    series is kept, not regenerated. The slow drift of v_c in NED is neglected in the model's
    added-mass term (Fossen treats the current as constant in NED), fine for T ≫ the vehicle's
    time constants.
    """

    def __init__(self, config: GaussMarkovCurrentConfig, seed: int) -> None:
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        self.config = config
        self.seed = int(seed)
        self._rng = current_rng(self.seed)
        self._processes = (config.speed, config.direction, config.vertical)
        self._coeffs = [None if p is None else p.coefficients(config.dt) for p in self._processes]
        self._blocks: list[np.ndarray] = []  # (_BLOCK, 3) rows [speed, direction, vertical]: 24 B a grid point

    def state(self, k: int) -> tuple[float, float, float]:
        """(speed, direction, vertical) at grid index k >= 0 (vertical 0 when not modelled)."""
        if k < 0:
            raise ValueError(f"grid index must be >= 0, got {k}")
        block, row = divmod(k, _BLOCK)
        while len(self._blocks) <= block:
            self._blocks.append(self._next_block())
        speed, direction, vertical = self._blocks[block][row].tolist()
        return speed, direction, vertical

    def velocity(self, t: float) -> np.ndarray:
        """v_c in NED (m/s) at t >= 0, linear between grid points."""
        if not (math.isfinite(t) and t >= 0.0):
            raise ValueError(f"time must be finite and >= 0, got {t!r}")
        x = t / self.config.dt
        k = math.floor(x + _GRID_EPS)
        a = max(0.0, x - k)
        v0 = self._ned(self.state(k))
        return v0 if a < _GRID_EPS else (1.0 - a) * v0 + a * self._ned(self.state(k + 1))

    def velocity_at_step(self, step: int, step_dt: float) -> np.ndarray:
        """v_c at physics step `step` (t = step·step_dt, the simulator's integer clock)."""
        return self.velocity(step * step_dt)

    def _ned(self, s: tuple[float, float, float]) -> np.ndarray:
        speed, direction, vertical = s
        return np.array([speed * math.cos(direction), speed * math.sin(direction), vertical])

    def _next_block(self) -> np.ndarray:
        """Grid points k = b·_BLOCK ... (b+1)·_BLOCK − 1; row i is driven by normal row i of the block's draw."""
        normals = self._rng.standard_normal((_BLOCK, 3))
        out = np.empty((_BLOCK, 3))
        if self._blocks:
            previous = self._blocks[-1][-1].tolist()
        else:  # k = 0 is the start value; its normal row is drawn but unused
            previous = [self.config.speed.start, self.config.direction.start,
                        0.0 if self.config.vertical is None else self.config.vertical.start]
        first = 0 if self._blocks else 1
        out[0] = previous
        for i in range(first, _BLOCK):
            xi = normals[i].tolist()
            for j, (process, coeff) in enumerate(zip(self._processes, self._coeffs, strict=True)):
                if process is not None:
                    phi, std = coeff
                    previous[j] = process.reflect(process.mean + phi * (previous[j] - process.mean) + std * xi[j])
            out[i] = previous
        return out

    def __repr__(self) -> str:
        return f"GaussMarkovCurrent(seed={self.seed}, {self.config})"


# ------------------------------------------------------------------------------ disturbance wrench


@dataclass(frozen=True)
class Sinusoid:
    """amplitude · sin(2π frequency_hz t + phase), phase in rad."""

    amplitude: float
    frequency_hz: float
    phase: float = 0.0

    def __call__(self, t: float) -> float:
        return self.amplitude * math.sin(2.0 * math.pi * self.frequency_hz * t + self.phase)


@dataclass(frozen=True)
class Signal:
    """bias + Σ sinusoids: the whole expression language of a disturbance component."""

    bias: float = 0.0
    terms: tuple[Sinusoid, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "terms", tuple(self.terms))
        values = [self.bias] + [v for s in self.terms for v in (s.amplitude, s.frequency_hz, s.phase)]
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"signal coefficients must be finite, got {self}")

    def __call__(self, t: float) -> float:
        return self.bias + sum(s(t) for s in self.terms)

    @property
    def is_zero(self) -> bool:
        return self.bias == 0.0 and all(s.amplitude == 0.0 for s in self.terms)


def _zero_signals() -> tuple[Signal, Signal, Signal]:
    return (Signal(), Signal(), Signal())


@dataclass(frozen=True)
class DisturbanceWrench:
    """An additive wrench τ_env(t) at the body origin, specified in NED ("ned") or FRD ("body") axes.

    Song & Arshad 2016 eq. (39): W = [10 + 5 sin(0.2π t), 0, 0] N along north, i.e.
    DisturbanceWrench("ned", force=(Signal(10, (Sinusoid(5, 0.1),)), Signal(), Signal())).
    An NED force and moment are rotated into the body, w = [Rᵀ F; Rᵀ M] (J^T W of the paper).
    """

    frame: str = "ned"
    force: tuple[Signal, Signal, Signal] = field(default_factory=_zero_signals)
    torque: tuple[Signal, Signal, Signal] = field(default_factory=_zero_signals)

    def __post_init__(self) -> None:
        if self.frame not in DISTURBANCE_FRAMES:
            raise ValueError(f"frame must be one of {DISTURBANCE_FRAMES}, got {self.frame!r}")
        for name in ("force", "torque"):
            value = tuple(getattr(self, name))
            if len(value) != 3 or not all(isinstance(s, Signal) for s in value):
                raise ValueError(f"{name} must be three Signals, got {value!r}")
            object.__setattr__(self, name, value)

    def in_frame(self, t: float) -> np.ndarray:
        """[F; M] (6,) at t in the frame it was given in."""
        return np.array([s(t) for s in (*self.force, *self.torque)])

    def wrench(self, t: float, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """Body-frame (FRD) τ_env (6,) at time t for attitude q (body -> NED, [w, x, y, z])."""
        w = self.in_frame(t)
        if self.frame == "body":
            return w
        R_T = rotation_matrix(np.asarray(q, dtype=float)).T
        return np.concatenate([R_T @ w[:3], R_T @ w[3:]])
