"""Leg geometry in NED: along-track, signed cross-track, closest point and the depth profile.

Conventions (Fossen / DUNE / MSS, not Chism):
  * course χ = atan2(ΔE, ΔN), NED heading of the leg, 0 = north, clockwise positive;
  * along-track x = (p − start)·t with t = [cos χ, sin χ] (horizontal, metres from the start);
  * cross-track e = (p − start)·n with n = [−sin χ, cos χ]: **positive to the RIGHT of the track**
    (looking along the course). Chism's y (X-right/Y-up, positive left) is −e.
So LOS ψ_d = χ − atan(e/Δ) steers a vehicle that is right of the track (e > 0) to the left.

Depth is not part of the horizontal geometry: a leg descends or climbs linearly with the
along-track fraction between its end depths, so the depth reference never leads the vehicle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Leg:
    """A straight leg from `start` to `end`, both [N, E, D] in metres."""

    start: np.ndarray
    end: np.ndarray
    _t: np.ndarray = field(init=False, repr=False, compare=False)
    _length: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        start = np.asarray(self.start, dtype=float).reshape(3)
        end = np.asarray(self.end, dtype=float).reshape(3)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        delta = end[:2] - start[:2]
        length = float(math.hypot(delta[0], delta[1]))
        # A purely vertical leg has no course; keep a defined (north) unit vector so the
        # functions stay finite, and let callers test `length` before trusting `course`.
        t = delta / length if length > 0.0 else np.array([1.0, 0.0])
        object.__setattr__(self, "_t", t)
        object.__setattr__(self, "_length", length)

    @property
    def length(self) -> float:
        """Horizontal length in metres."""
        return self._length

    @property
    def course(self) -> float:
        """NED course of the leg in rad, (−π, π]; 0 for a vertical leg."""
        return float(math.atan2(self._t[1], self._t[0]))

    @property
    def direction(self) -> np.ndarray:
        """Horizontal unit vector [N, E] along the leg."""
        return self._t.copy()

    @property
    def normal(self) -> np.ndarray:
        """Horizontal unit vector [N, E] pointing to the right of the leg."""
        return np.array([-self._t[1], self._t[0]])

    def along_track(self, p: np.ndarray) -> float:
        """Signed horizontal distance from the start, measured along the leg."""
        d = np.asarray(p, dtype=float)[:2] - self.start[:2]
        return float(d @ self._t)

    def cross_track(self, p: np.ndarray) -> float:
        """Signed horizontal distance from the track line, positive to the right of the course."""
        d = np.asarray(p, dtype=float)[:2] - self.start[:2]
        return float(d @ self.normal)

    def to_go(self, p: np.ndarray) -> float:
        """Along-track distance still to go to the end (≤ 0 once the end's normal line is crossed)."""
        return self._length - self.along_track(p)

    def along_rate(self, v_ned: np.ndarray) -> float:
        """Along-track component of a horizontal NED velocity."""
        return float(np.asarray(v_ned, dtype=float)[:2] @ self._t)

    def cross_rate(self, v_ned: np.ndarray) -> float:
        """Cross-track component (positive = drifting right) of a horizontal NED velocity."""
        return float(np.asarray(v_ned, dtype=float)[:2] @ self.normal)

    def depth_at(self, along: float) -> float:
        """Depth of the leg at an along-track distance, clamped to the leg's ends."""
        if self._length <= 0.0:
            return float(self.end[2])
        fraction = min(max(along / self._length, 0.0), 1.0)
        return float(self.start[2] + fraction * (self.end[2] - self.start[2]))

    def point_at(self, along: float) -> np.ndarray:
        """[N, E, D] of the leg at an along-track distance, clamped to the leg's ends."""
        x = min(max(along, 0.0), self._length)
        horizontal = self.start[:2] + x * self._t
        return np.array([horizontal[0], horizontal[1], self.depth_at(x)])

    def closest_point(self, p: np.ndarray) -> np.ndarray:
        """Foot of the horizontal perpendicular on the segment (clamped), at the leg's depth there."""
        return self.point_at(self.along_track(p))
