"""Fin-and-propeller actuation (fins + one propeller): wrench demand and surge speed to actuator values.

One `FinsPropellerActuation.step(tau, u)` per control step, the fin-and-propeller counterpart of allocation +
motor models for thruster vehicles:
  1. fins: `FinAllocator` (yaw and pitch moments; bow planes = -stern planes via SDV_FIN_LINKS),
     held at 0 rad below the fin minimum speed (no authority, flagged);
  2. propeller: `PropellerAllocator` inverts the net surge force X at speed u into rpm, clamped
     to ±max_rpm (flagged). A zero X demand at speed means "hold this speed", not "stop the shaft";
  3. actuator dynamics: fins `RateLimitedLag` (T_r = 0.5 s, rate 0.5 rad/s, ±fin limit), shaft a
     first-order rpm lag (`PropellerSpec.rpm_lag`, 0.5 s assumed); both start at rest (0 rad, 0 rpm);
  4. delivered = the interval mean over [t_k, t_k + dt) of each lag, and the achieved wrench is the
     allocators' model at the delivered values and the same speed u (fin c·u|u|·δ plus the
     propeller's net X). The model's δ² drag and propeller-wash terms are not in it.

Vectors are in ACTUATOR_NAMES order [rudder, stern_planes, bow_planes (rad), propeller (rpm)];
wrenches FRD. The node puts them on the wire as JointState: `position` = fin angle (rad, 0.0 for
the propeller), `velocity` = shaft speed (rad/s, 0.0 for fins), `effort` = the propeller's net
surge force X (N, thrust minus hull resistance, as in the achieved wrench) and 0.0 for fins.

The specs come from the vehicle's NpsAuv2Params (ρ, L, prime fin derivatives, fin and rpm
limits, propulsion constants), so a changed vehicle file changes the allocator with the plant.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from auv_common.nps_auv2_params import ACTUATOR_NAMES, NpsAuv2Params
from auv_control.actuator_lag import FIN_RATE_LIMIT, FIN_TIME_CONSTANT, RateLimitedLag
from auv_control.fins import SDV_FIN_LINKS, FinAllocator, FinResult, FinSpec
from auv_control.fins import SDV_FIN_MIN_SPEED as FIN_MIN_SPEED
from auv_control.propeller import PropellerAllocator, PropellerResult, PropellerSpec

__all__ = [
    "ACTUATOR_NAMES",
    "FIN_MIN_SPEED",
    "FinsPropellerActuation",
    "FinsPropellerStep",
    "fin_specs_from_params",
    "propeller_spec_from_params",
]

# Fin name -> the model coefficients (prime, scaled by (ρ/2)L^k) of its u²δ terms, per FRD DOF.
_FIN_TERMS: Mapping[str, Mapping[str, str]] = {
    "rudder": {"Y": "Ydr", "N": "Ndr"},
    "stern_planes": {"Z": "Zds", "M": "Mds"},
    "bow_planes": {"Z": "Zdb", "M": "Mdb"},
}


def fin_specs_from_params(params: NpsAuv2Params, min_speed: float = FIN_MIN_SPEED) -> tuple[FinSpec, ...]:
    """Rudder, stern and bow planes from the vehicle's own fin derivatives and limits (SI)."""
    return tuple(
        FinSpec(name, {dof: params.dimensional(coef) for dof, coef in terms.items()}, limit, min_speed)
        for (name, terms), limit in zip(_FIN_TERMS.items(), params.fin_limits, strict=True)
    )


def propeller_spec_from_params(params: NpsAuv2Params, time_constant: float = 0.5) -> PropellerSpec:
    """The propulsion law of the vehicle file (same constants the simulator's model uses)."""
    return PropellerSpec(
        name=ACTUATOR_NAMES[3], length=params.length, rho=params.rho, advance=params.speed_per_rpm,
        viscosity=params.viscosity, drag_c0=params.cd0, drag_c2=params.cd2, reynolds_ref=params.reynolds0,
        max_rpm=params.max_rpm, min_speed=params.min_speed, time_constant=time_constant,
    )


@dataclass(frozen=True)
class FinsPropellerStep:
    """One control step: commanded and delivered actuator vectors, achieved wrench, flags."""

    command: np.ndarray          # (4,) rad, rad, rad, rpm
    delivered: np.ndarray        # (4,) interval means over [t_k, t_k + dt)
    achieved: np.ndarray         # (6,) FRD wrench of `delivered` at speed u
    saturated: np.ndarray        # (4,) bool: fin on its limit / rpm clamped
    below_min_speed: bool        # fins held at 0 rad: no authority at this speed
    rpm_clamped: bool
    fins: FinResult | None       # None when the command was cut (watchdog)
    propeller: PropellerResult | None

    @property
    def any_saturated(self) -> bool:
        return bool(np.any(self.saturated))


class FinsPropellerActuation:
    """Wrench demand + surge speed -> fin angles and rpm through actuator lags (module docstring)."""

    def __init__(
        self,
        fins: Sequence[FinSpec],
        propeller: PropellerSpec,
        dt: float,
        links: Mapping[str, tuple[str, float]] = SDV_FIN_LINKS,
        fin_time_constant: float = FIN_TIME_CONSTANT,
        fin_rate_limit: float = FIN_RATE_LIMIT,
    ) -> None:
        self.fin_allocator = FinAllocator(fins, links)
        self.propeller_allocator = PropellerAllocator(propeller)
        self.fin_specs = tuple(fins)
        self.names = (*self.fin_allocator.names, propeller.name)
        self.min_speed = float(np.max(self.fin_allocator.min_speed))
        self.fin_lag = RateLimitedLag(dt, fin_time_constant, fin_rate_limit, self.fin_allocator.limits, n=len(fins))
        self.rpm_lag = propeller.rpm_lag(dt)

    @classmethod
    def from_params(cls, params: NpsAuv2Params, dt: float,
                    fin_min_speed: float = FIN_MIN_SPEED) -> FinsPropellerActuation:
        fins = fin_specs_from_params(params, fin_min_speed)
        names = tuple(f.name for f in fins) + (ACTUATOR_NAMES[3],)
        if names != ACTUATOR_NAMES:
            raise ValueError(f"actuator names {names} differ from the model's {ACTUATOR_NAMES}")
        return cls(fins, propeller_spec_from_params(params), dt)

    def achieved(self, delivered: np.ndarray, u: float) -> np.ndarray:
        """FRD wrench of fin angles + rpm at surge speed u, in the allocators' model."""
        tau = sum((f.wrench(float(a), u) for f, a in zip(self.fin_specs, delivered[:-1], strict=True)), np.zeros(6))
        tau[0] += self.propeller_allocator.spec.thrust(float(delivered[-1]), u)
        return tau

    def step(self, tau: np.ndarray | None, u: float) -> FinsPropellerStep:
        """Advance one control step; tau None = command cut (fins to 0 rad, shaft to 0 rpm)."""
        if not math.isfinite(u):
            raise ValueError(f"surge speed must be finite, got {u}")
        n_fins = len(self.fin_specs)
        if tau is None:
            fins, prop = None, None
            angles, rpm = np.zeros(n_fins), 0.0
            fin_sat, clamped = np.zeros(n_fins, dtype=bool), False
            below = abs(u) < self.min_speed
        else:
            tau = np.asarray(tau, dtype=float).reshape(6)
            fins = self.fin_allocator.allocate(tau, u)
            prop = self.propeller_allocator.allocate(float(tau[0]), u)
            angles, rpm = fins.angles, prop.rpm
            fin_sat, clamped, below = fins.saturated, prop.clamped, fins.no_authority
        command = np.append(angles, rpm)
        delivered = np.append(self.fin_lag.interval_mean_step(angles), self.rpm_lag.interval_mean_step(rpm))
        return FinsPropellerStep(
            command=command,
            delivered=delivered,
            achieved=self.achieved(delivered, u),
            saturated=np.append(fin_sat, clamped),
            below_min_speed=bool(below),
            rpm_clamped=bool(clamped),
            fins=fins,
            propeller=prop,
        )
