"""Control fins of a fin-and-propeller vehicle: description, force model and allocation of a wrench demand.

Force model (the SDV listing, Chism 1990 notes §1.3/§1.5): a fin at angle δ in a flow of surge
speed u gives the wrench c·u|u|·δ, c the dimensional derivatives per rad per (m/s)², e.g. the
rudder's c_Y = (ρ/2) L² Y'_δr and c_N = (ρ/2) L³ N'_δr. (Forces scale with L², moments with L³:
the u²δ terms are the listing's (ρ/2)L²(... + Y_δr u² δr) in sway and (ρ/2)L³(... + N_δr u² δr) in
yaw; the SI values below reproduce the notes' dimensional Y_δr = 7.9293 and N_δr = -66.430 in
slug-ft units.) u|u| rather than u²: the same deflection pushes the other way going astern.
The δ² drag terms (X_δrδr, ...) and the propeller-wash terms (Z_δsn, ...) are left to the
vehicle model: they are small, and an allocator that inverts them gains nothing.

No authority at low speed: below a fin's `min_speed` its force is too small to be worth a
deflection (at 0.5 m/s the SDV rudder has 7 % of its 6 ft/s authority) and a least-squares
inverse would slam it to the stop for any demand. Such a fin is held at 0 rad and flagged in
`FinResult.below_min_speed`; the node reports it on /diagnostics.

Sign convention (FRD, notes §1.3): positive rudder gives +Y and -N, i.e. turns the bow to port
(-ψ); a positive yaw demand (to starboard) therefore needs negative δr. Linked fins follow a
leader with a fixed gain: the SDV drives its bow planes as δb = -δs (listing DB = -DS·1.0).

Allocation: per independent group of channels (channels that share no weighted DOF are solved
apart, so the SDV's rudder and its stern + bow planes never interact) the weighted bounded least
squares min ||W (u|u| C δ - τ)|| s.t. |δ| <= limit; a group of one channel is a clipped scalar
projection (exact), larger groups go to scipy's bvls. Default weights: yaw and pitch moments only
(W = diag(0, 0, 0, 0, 1, 1)); give sway/heave weights to trade some moment for force.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

__all__ = [
    "DOF_KEYS",
    "SDV_FIN_LINKS",
    "SDV_LENGTH",
    "SDV_RHO",
    "FinAllocator",
    "FinResult",
    "FinSpec",
    "sdv_fin_specs",
]

DOF_KEYS = ("X", "Y", "Z", "K", "M", "N")
SDV_LENGTH = 17.4 * 0.3048  # m (5.3035), listing L = 17.4 ft
SDV_RHO = 1.94 * 515.378818  # kg/m³ (999.8), listing RHO = 1.94 slug/ft³
SDV_FIN_LIMIT = 0.4  # rad, listing clamp on DR and DS (±22.9°)
SDV_FIN_MIN_SPEED = 0.5  # m/s; our choice (not in the thesis): 7.5 % of the 6 ft/s authority
# Nondimensional fin derivatives (notes §1.3, prime system): forces × (ρ/2)L², moments × (ρ/2)L³.
SDV_FIN_PRIMES: Mapping[str, Mapping[str, float]] = {
    "rudder": {"Y": 2.7e-2, "N": -1.3e-2},
    "stern_planes": {"Z": -7.3e-2, "M": -4.1e-2},
    "bow_planes": {"Z": -2.6e-2, "M": 6.9e-3},
}
SDV_FIN_LINKS: Mapping[str, tuple[str, float]] = MappingProxyType({"bow_planes": ("stern_planes", -1.0)})
_SAT_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class FinSpec:
    """One fin (or a fin pair driven together). dof_coefficients: wrench per rad per (m/s)².

    Keys are FRD wrench components X Y Z K M N (N, N·m); limit_rad: symmetric deflection limit;
    min_speed: |u| (m/s) below which the fin has no authority.
    """

    name: str
    dof_coefficients: Mapping[str, float]
    limit_rad: float
    min_speed: float = 0.0

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("fin name must not be empty")
        coeffs = dict(self.dof_coefficients)
        unknown = sorted(set(coeffs) - set(DOF_KEYS))
        if unknown:
            raise ValueError(f"fin {self.name!r}: unknown DOF keys {unknown} (allowed: {list(DOF_KEYS)})")
        if not coeffs or not all(math.isfinite(float(v)) for v in coeffs.values()):
            raise ValueError(f"fin {self.name!r}: dof_coefficients must be finite and non-empty, got {coeffs}")
        if not (math.isfinite(self.limit_rad) and self.limit_rad > 0.0):
            raise ValueError(f"fin {self.name!r}: limit_rad must be > 0, got {self.limit_rad}")
        if not (math.isfinite(self.min_speed) and self.min_speed >= 0.0):
            raise ValueError(f"fin {self.name!r}: min_speed must be >= 0, got {self.min_speed}")
        object.__setattr__(self, "dof_coefficients", MappingProxyType({k: float(v) for k, v in coeffs.items()}))

    @classmethod
    def from_mapping(cls, data: Mapping[str, object]) -> FinSpec:
        """From a plain mapping (a vehicle file entry): name, dof_coefficients, limit_rad, min_speed."""
        allowed = {"name", "dof_coefficients", "limit_rad", "min_speed"}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise ValueError(f"fin entry: unknown keys {unknown} (allowed: {sorted(allowed)})")
        missing = sorted({"name", "dof_coefficients", "limit_rad"} - set(data))
        if missing:
            raise ValueError(f"fin entry {data.get('name', '?')!r}: missing {missing}")
        coeffs = data["dof_coefficients"]
        if not isinstance(coeffs, Mapping):
            raise ValueError(f"fin {data['name']!r}: dof_coefficients must be a mapping DOF -> value")
        return cls(
            name=str(data["name"]),
            dof_coefficients={str(k): float(v) for k, v in coeffs.items()},
            limit_rad=float(data["limit_rad"]),  # type: ignore[arg-type]
            min_speed=float(data.get("min_speed", 0.0)),  # type: ignore[arg-type]
        )

    @property
    def vector(self) -> np.ndarray:
        """(6,) wrench per rad per (m/s)², FRD order X Y Z K M N."""
        return np.array([self.dof_coefficients.get(k, 0.0) for k in DOF_KEYS])

    def wrench(self, angle: float, u: float) -> np.ndarray:
        """c·u|u|·δ, zero below min_speed."""
        if abs(u) < self.min_speed:
            return np.zeros(6)
        return self.vector * (u * abs(u) * angle)


def sdv_fin_specs(
    rho: float = SDV_RHO, length: float = SDV_LENGTH, min_speed: float = SDV_FIN_MIN_SPEED
) -> tuple[FinSpec, ...]:
    """SDV (NPS AUV II) rudder, stern planes and bow planes in SI, from the notes' §1.3 primes.

    Names are the simulator model's actuator names (nps_auv2: rudder, stern_planes, bow_planes).
    """
    force, moment = 0.5 * rho * length**2, 0.5 * rho * length**3
    scale = {"X": force, "Y": force, "Z": force, "K": moment, "M": moment, "N": moment}
    return tuple(
        FinSpec(name, {k: v * scale[k] for k, v in primes.items()}, SDV_FIN_LIMIT, min_speed)
        for name, primes in SDV_FIN_PRIMES.items()
    )


@dataclass(frozen=True)
class FinResult:
    """angles (rad, per fin), the wrench they make at this speed, what is missing, and flags."""

    angles: np.ndarray
    achieved: np.ndarray
    unmet: np.ndarray
    saturated: np.ndarray
    below_min_speed: np.ndarray

    @property
    def no_authority(self) -> bool:
        """Some fin is below its minimum speed and held at 0 rad."""
        return bool(np.any(self.below_min_speed))


class FinAllocator:
    """Wrench demand + surge speed -> fin angles (module docstring). Pure, no state.

    links: follower name -> (leader name, gain): δ_follower = gain·δ_leader (SDV: bow = -stern).
    dof_weights (6,): W, which DOFs the fins should serve and how much each counts.
    """

    def __init__(
        self,
        fins: Sequence[FinSpec],
        links: Mapping[str, tuple[str, float]] | None = None,
        dof_weights: Sequence[float] = (0.0, 0.0, 0.0, 0.0, 1.0, 1.0),
    ) -> None:
        self.fins = tuple(fins)
        self.names = [f.name for f in self.fins]
        if not self.fins or len(set(self.names)) != len(self.names):
            raise ValueError(f"fins must be a non-empty list with unique names, got {self.names}")
        weights = np.asarray(dof_weights, dtype=float).reshape(-1)
        if weights.shape != (6,) or not np.all(np.isfinite(weights)) or np.any(weights < 0.0):
            raise ValueError(f"dof_weights must be 6 finite non-negative numbers, got {dof_weights}")
        self.weights = weights
        self.C = np.column_stack([f.vector for f in self.fins])  # (6, n_fins)
        self.min_speed = np.array([f.min_speed for f in self.fins])
        self.limits = np.array([f.limit_rad for f in self.fins])
        self.G, self.channel_limits = self._channels(dict(links or {}))
        self._groups = self._independent_groups()

    def _channels(self, links: dict[str, tuple[str, float]]) -> tuple[np.ndarray, np.ndarray]:
        """G (n_fins x n_channels) with δ_fins = G δ_channels, and each channel's angle limit."""
        index = {n: i for i, n in enumerate(self.names)}
        for follower, (leader, gain) in links.items():
            if follower not in index or leader not in index:
                raise ValueError(f"fin link {follower!r} -> {leader!r}: unknown fin (known: {self.names})")
            if leader in links or follower == leader:
                raise ValueError(f"fin link {follower!r} -> {leader!r}: a leader must not follow another fin")
            if not (math.isfinite(gain) and gain != 0.0):
                raise ValueError(f"fin link {follower!r}: gain must be finite and non-zero, got {gain}")
        leaders = [i for i, n in enumerate(self.names) if n not in links]
        G = np.zeros((len(self.names), len(leaders)))
        limits = np.empty(len(leaders))
        for j, i in enumerate(leaders):
            G[i, j] = 1.0
            limits[j] = self.limits[i]
        for follower, (leader, gain) in links.items():
            j = leaders.index(index[leader])
            G[index[follower], j] = gain
            limits[j] = min(limits[j], self.limits[index[follower]] / abs(gain))
        return G, limits

    def _independent_groups(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Channels connected through a weighted DOF they both move: (channel indices, DOF rows)."""
        support = (np.abs(self.weights[:, None] * (self.C @ np.abs(self.G))) > 0.0).T  # (channels, 6)
        groups: list[tuple[np.ndarray, np.ndarray]] = []
        unassigned = set(range(support.shape[0]))
        while unassigned:
            members, rows = {min(unassigned)}, np.zeros(6, dtype=bool)
            grown = True
            while grown:
                rows = np.any(support[sorted(members)], axis=0)
                more = {j for j in unassigned if np.any(support[j] & rows)} - members
                grown = bool(more)
                members |= more
            unassigned -= members
            groups.append((np.array(sorted(members)), np.flatnonzero(rows)))
        return groups

    def allocate(self, tau: np.ndarray, u: float) -> FinResult:
        """Fin angles for the demand τ (FRD wrench) at surge speed u (m/s, through the water)."""
        tau = np.asarray(tau, dtype=float).reshape(-1)
        if tau.shape != (6,) or not np.all(np.isfinite(tau)) or not math.isfinite(u):
            raise ValueError(f"fin allocation needs a finite 6-vector demand and speed, got {tau}, {u}")
        below = np.abs(u) < self.min_speed
        effective = (self.C * (~below) * (u * abs(u))) @ self.G  # wrench per rad of each channel, now
        A = self.weights[:, None] * effective
        b = self.weights * tau
        delta = np.zeros(self.G.shape[1])
        for channels, rows in self._groups:
            if rows.size == 0:
                continue
            delta[channels] = self._solve_group(A[np.ix_(rows, channels)], b[rows], self.channel_limits[channels])
        angles = np.where(below, 0.0, self.G @ delta)
        achieved = (self.C * (~below) * (u * abs(u))) @ angles
        saturated = np.abs(angles) >= self.limits - _SAT_TOL
        return FinResult(angles=angles, achieved=achieved, unmet=tau - achieved, saturated=saturated,
                         below_min_speed=below)

    @staticmethod
    def _solve_group(A: np.ndarray, b: np.ndarray, limit: np.ndarray) -> np.ndarray:
        if A.shape[1] == 1:
            a = A[:, 0]
            norm2 = float(a @ a)
            return np.zeros(1) if norm2 == 0.0 else np.clip([float(a @ b) / norm2], -limit, limit)
        live = np.any(A != 0.0, axis=0)
        out = np.zeros(A.shape[1])
        if live.any():
            with np.errstate(divide="ignore", invalid="ignore"):
                from scipy.optimize import lsq_linear  # imported on first use: start-up stays light

                sol = lsq_linear(A[:, live], b, bounds=(-limit[live], limit[live]), method="bvls", tol=1e-12)
            out[live] = np.clip(sol.x, -limit[live], limit[live])
        return out
