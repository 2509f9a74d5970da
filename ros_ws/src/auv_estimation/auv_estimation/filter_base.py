"""The answers of a navigation filter without the optional capabilities (filters.NavigationFilter).

A filter inherits these and overrides what it can do, as a switching rule inherits RuleBase: set_pose
refused (False), no sensor timeouts tracked, no events, no water-current states.
"""

from __future__ import annotations

import numpy as np


class WithoutOptionalCapabilities:
    """set_pose refused, never silent, no events, no current (each an explicit answer, never probed)."""

    can_estimate_current = False
    has_current = False

    def set_pose(self, t: float, position_ned: np.ndarray, quaternion: np.ndarray, cov6: np.ndarray) -> bool:
        """Refused (False): this filter takes no imposed pose."""
        return False

    def health(self, t: float) -> list[tuple[int, str, float]]:
        """No sensor timeouts are tracked: never silent."""
        return []

    def take_events(self) -> list[str]:
        """No lock-out re-initialisations to report."""
        return []

    def current_ned(self) -> np.ndarray | None:
        return None

    def current_covariance_ned(self) -> np.ndarray | None:
        return None
