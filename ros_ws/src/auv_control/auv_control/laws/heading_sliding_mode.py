"""Heading sliding-mode law for the SDV: the rudder tracks the planner's ψ_d, so LOS/ILOS/ALOS act on it.

Why: Chism's sdv_* laws steer the cross-track error themselves and ignore the planner's heading
reference, so the mission's guidance law (LOS, ILOS, ALOS; auv_guidance/heading_laws.py) has no
effect on a vehicle they fly. This law closes the loop on heading alone, as a vehicle that steers
by heading (the guidance's premise: ψ_d in, cross-track handled by the path-following law).

Design (the same method and model as sliding_mode_design, on the heading subsystem; Healey & Lienard's
heading sliding mode): the thesis's design model at the design speed u restricted to
x = [ψ − ψ_d, v, r] (ψ̇ = r, v̇ = a11 u v + a12 u r + b1 u² δ, ṙ = a21 u v + a22 u r + b2 u² δ),
K by Ackermann's formula with eig(A − bK) = {0, heading.pole1, heading.pole2}, k = −K and s the left
null vector of A − bK normalised to sᵀb = −‖b‖ (sliding_mode_design.sliding_gains). The rudder is

    δ = k·x + k_n sat(σ/φ),   σ = sᵀx,   clamped to the rudder limit,

so σ̇ = −‖b‖ k_n sat(σ/φ) on the design model (σ → 0), and on σ = 0 the heading error decays with
the two poles. The equilibrium of a steady ψ_d is x = 0: no steady heading error without a
disturbing yaw moment, and a uniform current makes none (the flow over the hull is the water's).
Gains are designed at construction from the vehicle file, never typed in; k_n and φ keep the
thesis's meaning (same normalisation of s).

Depth/pitch through the planes, rpm speed loop and the exact wrench (N = c_N u|u| δr, inverted by
fins_propeller_actuation to δr) are CrossTrackSlidingModeLaw's (cross_track_sliding_mode.py), inherited, with
their parameters. The
reference's yaw is used on every leg kind (leg, station, homing, hold); ψ_d is taken as given
(no ψ̇_d feed-forward: the LOS reference moves slowly against the heading poles).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from auv_common.frames import wrap_angle
from auv_common.nav_types import NavState, Reference
from auv_common.nps_auv2_params import FT
from auv_common.rotations import euler_from_quaternion
from auv_control.laws.base import InvalidControlParamsError
from auv_control.laws.cross_track_sliding_mode import (
    CrossTrackSlidingModeLaw,
    loop_params,
    require_fin_vehicle,
    velocity_through_water,
)
from auv_control.laws.cross_track_steering import sliding_command
from auv_control.laws.sliding_mode_design import (
    DesignModel,
    SlidingGains,
    check_design_speed,
    design_model,
    sliding_gains,
)

__all__ = ["HeadingSteering", "HeadingSlidingModeLaw", "heading_gains"]

_HEADING: dict[str, tuple[float, str, float, float]] = {
    "heading.pole1": (-0.35, "Heading pole 1 (1/s) on the sliding surface (the thesis's steering pole -0.35).",
                      -50.0, 0.0),
    "heading.pole2": (-0.36, "Heading pole 2 (1/s) on the sliding surface (the thesis's steering pole -0.36).",
                      -50.0, 0.0),
}


def heading_gains(model: DesignModel, speed_ft: float, poles: tuple[float, float]) -> SlidingGains:
    """k, s of the heading law for x = [ψ − ψ_d, v, r] at speed_ft (ft/s); ValueError naming why not."""
    check_design_speed(speed_ft)
    if len(poles) != 2:
        raise ValueError(f"the heading design needs 2 poles besides the one at 0, got {len(poles)}")
    A, b = model.matrices(speed_ft)
    return sliding_gains(A[:3, :3], b[:3], poles, speed_ft)


class HeadingSteering:
    """The heading law's rudder (thesis units inside); `sigma` and `vc_hat` as CrossTrackSlidingModeLaw reports them."""

    def __init__(self, gains: SlidingGains, k_n: float, phi: float, rudder_limit: float) -> None:
        self.gains, self.k_n, self.phi, self.rudder_limit = gains, k_n, phi, rudder_limit
        self.vc_hat = 0.0  # no current estimate: compensation is the guidance's job
        self.reset()

    def reset(self) -> None:
        self.sigma = 0.0

    def step(self, heading_error: float, v_ft: float, r: float) -> float:
        """Rudder angle (rad) for ψ − ψ_d (rad, wrapped here), sway v (ft/s) and yaw rate r (rad/s)."""
        x = np.array([wrap_angle(heading_error), v_ft, r])
        delta, self.sigma = sliding_command(self.gains, x, self.k_n, self.phi)
        return max(-self.rudder_limit, min(self.rudder_limit, delta))


class HeadingSlidingModeLaw(CrossTrackSlidingModeLaw):
    """Heading sliding-mode rudder + the SDV's planes and rpm loops (module docstring)."""

    name = "sdv_heading"
    summary = "SDV heading sliding mode flying the planner's LOS / ILOS / ALOS heading."
    variant = "heading"

    @classmethod
    def param_table(cls) -> dict[str, tuple[float, str, float, float]]:
        return {**loop_params(), **_HEADING}

    def make_steering(self, vehicle: Any) -> HeadingSteering:
        vehicle = require_fin_vehicle(vehicle, self.name)
        p = self.params
        try:
            gains = heading_gains(design_model(vehicle), p["design.speed"] / FT,
                                  (p["heading.pole1"], p["heading.pole2"]))
        except ValueError as exc:
            raise InvalidControlParamsError(f"control law '{self.name}': {exc}") from None
        return HeadingSteering(gains, p["steering.k_n"], p["steering.phi"], vehicle.fin_limits[0])

    def rudder(self, state: NavState, ref: Reference, dt: float) -> float:
        _, _, yaw = euler_from_quaternion(state.quaternion)
        nu = velocity_through_water(state)
        return self.steering.step(float(yaw) - float(ref.yaw), float(nu[1]) / FT, float(nu[5]))
