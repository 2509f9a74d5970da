"""Main propeller of a fin-and-propeller vehicle: the SDV propulsion model and its inverse (rpm from surge).

Model (Chism's listing, Chism 1990 notes §1.7, here in SI):
    u_e = u, or +min_speed when |u| < min_speed                          listing guard X1TEST = 0.1 ft/s
    η   = a·rpm / u_e                                                   a = 0.012 ft/s per rpm = 0.0036576 m/s
    Re  = |u_e| L / ν;   C_D0 = c0 + c2 (Re - Re_ref)²                  c0 = 0.00385, c2 = 1.296e-17, Re_ref = 1.2e7
    X   = (ρ/2) L² u_e² C_D0 (η|η| - 1)
X is the net axial force: propeller thrust minus the hull's resistance C_D0. So X = 0 at the
design advance ratio η = 1 (rpm = u / a: 6 ft/s holds at 500 rpm, the clamp), and a zero surge
demand at speed means "keep this speed", not "stop the shaft". ν is the listing's printed
8.47e-4 ft²/s (7.87e-5 m²/s), which the notes flag as 60x water's; it only shifts C_D0.
The propeller-wash coupling ε (Z_δsn, M_qn, ...) belongs to the vehicle model, not here.

Inverse: η|η| = 1 + X / ((ρ/2) L² u_e² C_D0), rpm = η u_e / a, clamped to ±max_rpm (flagged).
The shaft speed follows the command through a first-order lag (`rpm_lag`), whose time constant
the thesis does not give: 0.5 s is our assumption.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields

import numpy as np

from auv_control.actuator_lag import RateLimitedLag
from auv_control.fins import SDV_LENGTH, SDV_RHO

__all__ = ["PropellerAllocator", "PropellerResult", "PropellerSpec", "sdv_propeller_spec"]

FT = 0.3048


@dataclass(frozen=True)
class PropellerSpec:
    """SDV-type propulsion model parameters, SI (module docstring for the meaning of each)."""

    name: str = "propeller"
    length: float = SDV_LENGTH
    rho: float = SDV_RHO
    advance: float = 0.012 * FT  # m/s per rpm: η = advance·rpm/u
    viscosity: float = 8.47e-4 * FT**2  # m²/s, as printed in the listing
    drag_c0: float = 0.00385
    drag_c2: float = 1.296e-17
    reynolds_ref: float = 1.2e7
    max_rpm: float = 500.0
    min_speed: float = 0.1 * FT  # m/s, the listing's X1TEST guard
    time_constant: float = 0.5  # s, rpm lag (assumed)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "name":
                if not value:
                    raise ValueError("propeller name must not be empty")
                continue
            if not math.isfinite(value):
                raise ValueError(f"propeller {self.name!r}: {f.name} must be finite, got {value}")
            if f.name not in ("drag_c2", "reynolds_ref") and not value > 0.0:
                raise ValueError(f"propeller {self.name!r}: {f.name} must be > 0, got {value}")

    @classmethod
    def from_mapping(cls, data: Mapping[str, object]) -> PropellerSpec:
        """From a plain mapping (a vehicle file entry); missing keys take the SDV values."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"propeller entry: unknown keys {unknown} (allowed: {sorted(known)})")
        return cls(**{k: (str(v) if k == "name" else float(v)) for k, v in data.items()})  # type: ignore[arg-type]

    def as_mapping(self) -> dict[str, object]:
        return asdict(self)

    def effective_speed(self, u: float) -> float:
        """The listing's guard "if |u| < 0.1: u = 0.1" (unsigned, as nps_auv2 does it)."""
        return float(u) if abs(u) >= self.min_speed else self.min_speed

    def drag_coefficient(self, u_e: float) -> float:
        reynolds = abs(u_e) * self.length / self.viscosity
        return self.drag_c0 + self.drag_c2 * (reynolds - self.reynolds_ref) ** 2

    def _force_scale(self, u_e: float) -> float:
        return 0.5 * self.rho * self.length**2 * u_e * u_e * self.drag_coefficient(u_e)

    def thrust(self, rpm: float, u: float) -> float:
        """Net surge force X (N) at shaft speed rpm and surge speed u (m/s)."""
        u_e = self.effective_speed(u)
        eta = self.advance * rpm / u_e
        return self._force_scale(u_e) * (eta * abs(eta) - 1.0)

    def rpm_for(self, thrust: float, u: float) -> float:
        """Unclamped inverse of `thrust`: the rpm giving this net surge force at speed u."""
        u_e = self.effective_speed(u)
        q = 1.0 + thrust / self._force_scale(u_e)
        return math.copysign(math.sqrt(abs(q)), q) * u_e / self.advance

    def rpm_lag(self, dt: float) -> RateLimitedLag:
        """First-order shaft-speed lag at node period dt, clamped to ±max_rpm."""
        return RateLimitedLag(dt, self.time_constant, limit=self.max_rpm)


def sdv_propeller_spec() -> PropellerSpec:
    """The SDV (NPS AUV II) propeller of Chism's listing, SI."""
    return PropellerSpec()


@dataclass(frozen=True)
class PropellerResult:
    """rpm command (clamped), the net surge force it gives, whether the clamp bit, what is missing."""

    rpm: float
    thrust: float
    clamped: bool
    unmet: float


class PropellerAllocator:
    """Surge demand + speed -> rpm through the inverted propulsion model, clamped to ±max_rpm."""

    def __init__(self, spec: PropellerSpec) -> None:
        self.spec = spec

    def allocate(self, surge: float, u: float) -> PropellerResult:
        if not (math.isfinite(surge) and math.isfinite(u)):
            raise ValueError(f"propeller allocation needs a finite demand and speed, got {surge}, {u}")
        wanted = self.spec.rpm_for(surge, u)
        rpm = float(np.clip(wanted, -self.spec.max_rpm, self.spec.max_rpm))
        thrust = self.spec.thrust(rpm, u)
        return PropellerResult(rpm=rpm, thrust=thrust, clamped=rpm != wanted, unmet=surge - thrust)
