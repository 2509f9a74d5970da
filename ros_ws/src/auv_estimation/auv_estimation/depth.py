"""Pressure -> depth for the estimator: hydrostatics of a uniform water column.

Lives in the estimator, not the simulator, because a real pressure driver reports pascals and
the water density, gravity and surface pressure are tuning of the navigation solution.
"""

from __future__ import annotations


def depth_from_pressure(pressure_pa: float, atmospheric: float, rho: float, gravity: float) -> float:
    """d = (p - p_atm) / (rho g), metres positive down."""
    return (pressure_pa - atmospheric) / (rho * gravity)


def depth_variance(pressure_var: float, rho: float, gravity: float) -> float:
    """Variance of d from the pressure variance (Pa^2): the map is linear, so var / (rho g)^2."""
    return pressure_var / (rho * gravity) ** 2
