"""Closed-loop SDV runs for the Chism experiments (tests/test_sdv_*.py): the laws on two plants.

* `linear_run`: the thesis's design model (eq. 2.1) with the nonlinear kinematics
  ẏ = v cos ψ + u sin ψ + v_c (notes §8's [D] predictions use exactly this), driven through the
  steering core in thesis units. Euler at dt, as the listing.
* `nonlinear_run`: the full 6-DOF NPS AUV II model (auv_dynamics.nps_auv2, RK4) flown by a
  registered SDV law through its wrench, turned back into fins and rpm by the same
  `FinsPropellerActuation` inversion the actuation node runs (commanded values applied, no servo lag:
  the thesis's baseline; the DEC laws' observer is then fed the command, steering.servo_model 0).
  The guidance is told the rudder held over the previous step, as the planner reads it off
  actuators/state in the graph. The law sees the vehicle's velocity through the water, as the thesis's
  u, v, r are (notes §1.5); guidance is the planner's pure core (WaypointTracker) on a mission.

Both return per-step histories so the tests compute their figures from the simulation.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field

import numpy as np

from auv_common.nav_types import NavState, Reference
from auv_common.nps_auv2_params import FT
from auv_common.rotations import euler_from_quaternion, quaternion_from_euler, rotation_matrix
from auv_common.vehicle import load_vehicle
from auv_control.fins_propeller_actuation import FinsPropellerActuation
from auv_control.laws import make_control_law
from auv_control.laws.cross_track_steering import INTEGRAL_VARIANTS, LegMeasurement, SteeringCore, SteeringSettings
from auv_control.laws.sliding_mode_design import design_gains, design_model
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.nps_auv2 import NpsAuv2Model

OBSERVER_LAWS = ("sdv_dec", "sdv_modified_dec")

L = 17.4  # ft, the SDV's length: the thesis's positions are in ship lengths
U = 6.0  # ft/s
SDV = load_vehicle("sdv")
MODEL = NpsAuv2Model(SDV)
DESIGN = design_model(SDV)
DEPTH = 10.0  # m, the runs' depth (start and reference)


@dataclass
class LinearRun:
    t: np.ndarray
    y: np.ndarray  # ft
    psi: np.ndarray  # ψ − α, rad
    rudder: np.ndarray
    vc_hat: np.ndarray  # ft/s


def linear_run(variant: str, k_n: float, xi: float = 0.0, vc: float = 1.4142, duration: float = 400.0,
               dt: float = 0.01, phi: float = 0.5) -> LinearRun:
    """Straight leg (α = 0), start on the track heading along it, lateral current vc (ft/s)."""
    poles = [-0.35, -0.36, -0.37] + ([-0.05] if variant in INTEGRAL_VARIANTS else [])
    gains = design_gains(DESIGN, U, poles)
    core = SteeringCore(DESIGN, gains, SteeringSettings(variant, k_n=k_n, phi=phi, xi=xi, known_current_ned=(0.0, vc)))
    m = DESIGN
    psi = v = r = y = x = 0.0
    n = round(duration / dt)
    out = np.empty((n, 4))
    for i in range(n):
        d = core.step(LegMeasurement(psi, v, r, y, x, U, 0.0), dt, (0.0, 0.0))
        dv = m.a11 * U * v + m.a12 * U * r + m.b1 * U * U * d
        dr = m.a21 * U * v + m.a22 * U * r + m.b2 * U * U * d
        dy = v * math.cos(psi) + U * math.sin(psi) + vc
        dx = U * math.cos(psi) - v * math.sin(psi)
        psi, v, r, y, x = psi + dt * r, v + dt * dv, r + dt * dr, y + dt * dy, x + dt * dx
        out[i] = (y, psi, d, core.vc_hat)
    return LinearRun(np.arange(1, n + 1) * dt, out[:, 0], out[:, 1], out[:, 2], out[:, 3])


@dataclass
class NonlinearRun:
    t: np.ndarray
    position: np.ndarray  # (n, 3) NED, m
    yaw: np.ndarray
    rudder: np.ndarray  # commanded (after the inversion), rad
    law_rudder: np.ndarray  # what the law computed, rad
    current_estimate: np.ndarray  # law's v̂_c (m/s), 0 for laws without an observer
    leg: np.ndarray  # active leg index per step
    switches: list = field(default_factory=list)  # the guidance's SwitchEvents
    completed: bool = False


def initial_state(yaw: float = 0.0, depth: float = DEPTH, speed: float = U * FT) -> np.ndarray:
    return np.concatenate([[0.0, 0.0, depth], quaternion_from_euler(0.0, 0.0, yaw), [speed, 0, 0, 0, 0, 0]])


def fixed_leg(course: float, through=(0.0, 0.0, DEPTH)):
    """A guidance stand-in: one infinite leg through `through` with NED course `course`."""

    def guide(_t: float, _state: NavState, _rudder: float | None = None) -> tuple[Reference, int]:
        return Reference(position_ned=np.asarray(through, float), yaw=course,
                         velocity_body=np.array([U * FT, 0.0, 0.0]), course=course), 0

    return guide


def mission_guidance(guidance):
    """Adapt the planner's WaypointTracker core to the runner."""

    def guide(t: float, state: NavState, rudder: float | None = None) -> tuple[Reference, int]:
        out = guidance.update(t, state, rudder)
        return out.reference, guidance.leg_index

    return guide


def nonlinear_run(law_name: str, params: dict, guide, duration: float, dt: float = 0.1,
                  current_ned=(0.0, 0.0, 0.0), x0: np.ndarray | None = None, noise=None, nav_every: int = 1,
                  rng_seed: int = 0, guidance=None, servo: bool = False) -> NonlinearRun:
    """Fly `law_name` on the 6-DOF SDV. noise: (σψ rad, σr rad/s, σy m) on the law's inputs (Ch. VII);
    nav_every: position (hence y) refreshed every n steps, held in between (Figs. 55–62); servo: apply
    the actuation's lagged, rate-limited fin and shaft outputs (as the graph does) instead of the commands."""
    if not servo and law_name in OBSERVER_LAWS:  # no fin servo in the plant: none in the observer's model
        params = {"steering.servo_model": 0.0, **params}
    law = make_control_law(law_name, params, SDV)
    actuation = FinsPropellerActuation.from_params(SDV, dt)
    current = np.asarray(current_ned, dtype=float)
    x = initial_state() if x0 is None else np.asarray(x0, float).copy()
    rng = np.random.default_rng(rng_seed)
    n = round(duration / dt)
    hist = np.zeros((n, 9))
    nav_position = x[:3].copy()
    completed = False
    rudder_flown = None  # the last step's rudder held: what the planner reads off actuators/state
    takes_rudder = len(inspect.signature(guide).parameters) >= 3  # guide(t, state[, rudder])
    for i in range(n):
        t = i * dt
        q = x[3:7]
        nu = x[7:13].copy()
        nu[:3] -= rotation_matrix(q).T @ current  # the thesis's u, v, w: through the water
        if i % nav_every == 0:
            nav_position = x[:3].copy()
        position, quat = nav_position.copy(), q.copy()
        if noise is not None:
            roll, pitch, yaw = euler_from_quaternion(q)
            quat = quaternion_from_euler(roll, pitch, yaw + rng.normal(0.0, noise[0]))
            nu[5] += rng.normal(0.0, noise[1])
            position[:2] += rng.normal(0.0, noise[2], 2)  # σ on each axis, so σ on the cross-track
        state = NavState(position_ned=position, quaternion=quat, velocity_body=nu)
        ref, leg = guide(t, state, rudder_flown) if takes_rudder else guide(t, state)
        if guidance is not None and guidance.completed:
            completed = True
            hist = hist[:i]
            break
        tau = law.compute(state, ref, dt)
        command = actuation.fin_allocator.allocate(tau, float(nu[0])).angles
        rpm = actuation.propeller_allocator.allocate(float(tau[0]), float(nu[0])).rpm
        act = np.array([command[0], command[1], command[2], rpm])
        if servo:
            act = actuation.step(tau, float(nu[0])).delivered
        rudder_flown = float(act[0])
        x = step_vehicle(MODEL, x, act, dt, current)
        hist[i] = (t, *x[:3], euler_from_quaternion(x[3:7])[2], command[0], law.last["rudder"],
                   law.last["current_estimate"], leg)
    switches = list(guidance.switch_log) if guidance is not None else []
    return NonlinearRun(hist[:, 0], hist[:, 1:4], hist[:, 4], hist[:, 5], hist[:, 6], hist[:, 7],
                        hist[:, 8].astype(int), switches, completed)


def cross_track_ft(position: np.ndarray, course: float, through=(0.0, 0.0)) -> np.ndarray:
    """Cross-track (ft, positive right) of NED positions from the line through `through` at `course`."""
    n = np.array([-math.sin(course), math.cos(course)])
    return ((position[:, :2] - np.asarray(through)[:2]) @ n) / FT
