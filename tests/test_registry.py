"""One registry pattern (auv_common.registry): a toy switching rule, allocator and filter, each one class plus
one registry line, flown or used through the same entry points as the shipped ones (docs/architecture.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_harness import BIASED_SENSORS, survey_commands
from nav_harness import fly as fly_nav
from test_guidance_simulation import DT, corner_switches, default
from test_guidance_simulation import fly as fly_guidance

from auv_common.actuators import allocation_matrix
from auv_common.nav_types import NavState
from auv_common.registry import Registry, UnknownName
from auv_common.rotations import rotation_matrix
from auv_common.samples import DvlSample, ImuSample, UsblSample
from auv_common.vehicle import load_vehicle
from auv_control.allocation import unactuated_dofs
from auv_control.allocators import ALLOCATORS, AllocationSettings, make_allocator
from auv_control.parameters import THRUSTER_PARAMETERS
from auv_estimation.ekf_config import EkfConfig
from auv_estimation.filter_base import WithoutOptionalCapabilities
from auv_estimation.filters import NAVIGATION_FILTERS
from auv_estimation.parameters import ESTIMATOR_PARAMETERS
from auv_guidance.mission import SWITCHING_MODES
from auv_guidance.switching import SWITCHING_RULES, Acceptance, Motion
from auv_guidance.track import Leg

pytestmark = pytest.mark.unit


# ---------------------------------------------------------------- the registry itself

def test_unknown_name_is_one_line_naming_the_choices() -> None:
    registry = Registry("widget", {"a": int, "b": float})
    with pytest.raises(UnknownName) as info:
        registry.create("c", 1)
    assert str(info.value) == "unknown widget 'c'; choose from 'a', 'b'"
    assert isinstance(info.value, ValueError) and "\n" not in str(info.value)
    assert registry.create("b", "2.5") == 2.5
    with pytest.raises(ValueError, match="already registered"):
        registry.register("a", str)


def test_registry_keys_are_the_parameter_choices() -> None:
    specs = {s.name: s for s in (*THRUSTER_PARAMETERS, *ESTIMATOR_PARAMETERS)}
    assert specs["allocator"].choices == ALLOCATORS.names() == ("pseudo_inverse", "constrained")
    assert specs["ekf.process_model"].choices == NAVIGATION_FILTERS.names() == ("ins", "constant_velocity")
    assert SWITCHING_RULES.names() == SWITCHING_MODES


@pytest.fixture
def registered():
    """register(registry, name, factory) for the test's duration."""
    added: list[tuple[Registry, str]] = []

    def register(registry: Registry, name: str, factory) -> None:
        registry.register(name, factory)
        added.append((registry, name))

    yield register
    for registry, name in added:
        registry.unregister(name)


# ---------------------------------------------------------------- a toy switching rule

class Halfway(Acceptance):
    """Toy rule: the acceptance rules, then switch as soon as half the leg is flown."""

    def reason(self, leg: Leg, upcoming: Leg | None, motion: Motion) -> str | None:
        found = super().reason(leg, upcoming, motion)
        if found is not None:
            return found
        return "halfway" if leg.to_go(motion.position) <= 0.5 * leg.length else None


def test_a_toy_switching_rule_flies_the_survey(registered) -> None:
    registered(SWITCHING_RULES, "halfway", lambda mission, vehicle: Halfway(mission.acceptance_radius))
    run = fly_guidance(default(switching="halfway"))
    assert run.completed_at is not None
    corners = corner_switches(run)
    assert corners and all(ev.reason == "halfway" for ev in corners)
    for ev in corners:  # at the first update past half the leg: within one step's travel of L/2
        leg = run.guidance.legs[ev.from_leg]
        speed = run.guidance.mission.waypoints[ev.from_leg].speed
        assert 0.5 * leg.length - speed * DT - 1e-9 <= ev.along_track_to_go <= 0.5 * leg.length


# ---------------------------------------------------------------- a toy allocator

class DirectionPreserving:
    """Toy allocator: B⁺τ scaled down as a whole until every thruster is within its limits, so a saturated
    demand is delivered shrunk but never bent (the pseudo-inverse's per-thruster clip bends it)."""

    fallbacks = 0

    def __init__(self, B: np.ndarray, f_min: np.ndarray, f_max: np.ndarray) -> None:
        self.B, self.f_min, self.f_max = B, f_min, f_max
        self.B_pinv = np.linalg.pinv(B)

    @property
    def unactuated(self) -> list[int]:
        return unactuated_dofs(self.B)

    def thrust(self, tau: np.ndarray) -> np.ndarray:
        f = self.B_pinv @ tau
        limit = np.where(f > 0.0, self.f_max, -self.f_min)
        ratio = np.where(np.abs(f) > 1e-12, limit / np.maximum(np.abs(f), 1e-12), np.inf)
        return min(1.0, float(np.min(ratio))) * f


def test_a_toy_allocator_is_made_as_the_thruster_node_makes_it(registered) -> None:
    registered(ALLOCATORS, "direction_preserving", lambda B, lo, hi, settings: DirectionPreserving(B, lo, hi))
    thrusters = load_vehicle("ibubble").thrusters
    B = allocation_matrix(thrusters)
    f_min = np.array([t.min_thrust for t in thrusters])
    f_max = np.array([t.max_thrust for t in thrusters])
    tau = np.array([200.0, 0.0, 0.0, 0.0, 0.0, 20.0])  # far past the surge authority, with a yaw moment
    toy = make_allocator("direction_preserving", B, f_min, f_max, AllocationSettings())
    f = toy.thrust(tau)
    assert np.all(f <= f_max + 1e-9) and np.all(f >= f_min - 1e-9)
    achieved = B @ f
    assert achieved[5] / achieved[0] == pytest.approx(tau[5] / tau[0], rel=1e-9)  # shrunk, not bent
    clipped = B @ make_allocator("pseudo_inverse", B, f_min, f_max).thrust(tau)
    assert abs(clipped[5] / clipped[0] - tau[5] / tau[0]) > 1e-3  # the clip bends the same demand
    # a failed thruster: the node's path (ReducedAllocator around the registered factory) commands it 0 N
    reduced = make_allocator("direction_preserving", B, f_min, f_max, AllocationSettings(), failed=[2])
    f3 = reduced.thrust(np.array([10.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    assert f3[2] == 0.0 and (B @ f3)[0] == pytest.approx(10.0, rel=1e-6)
    with pytest.raises(UnknownName, match="choose from 'pseudo_inverse', 'constrained', 'direction_preserving'"):
        make_allocator("lp", B, f_min, f_max)


# ---------------------------------------------------------------- a toy navigation filter

class LastFix(WithoutOptionalCapabilities):
    """Toy filter: position = the last USBL fix, attitude = the last IMU quaternion, velocity = the last DVL
    bottom track. No prediction: between fixes the estimate lags the vehicle by up to one fix period.
    set_pose, health, events and current: the refusals/empty answers of WithoutOptionalCapabilities."""

    def __init__(self, config: EkfConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        self.state, self._t, self._seen = NavState(), None, set()
        self._fix_var = np.full(3, np.inf)

    @property
    def time(self) -> float | None:
        return self._t

    @property
    def initialised(self) -> bool:
        return {"usbl", "imu"} <= self._seen

    def statistics(self) -> dict[str, int]:
        return {}

    def process(self, samples) -> list:
        for s in sorted(samples, key=lambda s: s.t):
            if isinstance(s, UsblSample):  # the toy's own sample handling, not dispatch on a part
                self.state.position_ned = np.array(s.position_ned, dtype=float)
                self._fix_var = np.broadcast_to(np.asarray(s.var, dtype=float), (3,)).copy()
                self._seen.add("usbl")
            elif isinstance(s, ImuSample):
                self.state.quaternion = np.array(s.quaternion, dtype=float)
                self._seen.add("imu")
            elif isinstance(s, DvlSample) and s.bottom_lock:
                self.state.velocity_body = np.r_[s.velocity, 0.0, 0.0, 0.0]
        return []

    def predict_to(self, t: float) -> bool:
        self._t = t
        return True

    def nav_state(self) -> NavState:
        return NavState(self.state.position_ned.copy(), self.state.quaternion.copy(), self.state.velocity_body.copy())

    def covariance(self) -> np.ndarray:
        return np.diag(np.r_[self._fix_var, np.full(3, 0.01)])

    def pose_covariance_ned(self) -> np.ndarray:
        return self.covariance()

    def twist_covariance_body(self) -> np.ndarray:
        return np.eye(6) * 0.01


def test_a_toy_filter_is_chosen_by_process_model_and_navigates(registered) -> None:
    registered(NAVIGATION_FILTERS, "last_fix", LastFix)
    duration = 60.0
    toy = fly_nav(survey_commands(), duration, seed=4, params={"process_model": "last_fix"})
    assert isinstance(toy.filter, LastFix)  # what `ekf.process_model: last_fix` builds
    ins = fly_nav(survey_commands(), duration, seed=4)
    on = ~np.isnan(toy.estimate[:, 0]) & (toy.t >= 5.0)
    error = np.hypot(*(toy.estimate[on, :2] - toy.truth[on, :2]).T)
    # a fix held for up to one USBL period (1 Hz) while the vehicle moves at its surge speed, plus the fix's
    # noise (sigma 0.15 m per axis; 4 sigma horizontally)
    usbl = BIASED_SENSORS["usbl"]
    bound = float(np.max(np.abs(toy.surge))) / usbl["rate"] + 4.0 * math.sqrt(2.0) * usbl["noise"] + 0.05
    assert float(np.max(error)) <= bound
    ins_error = np.hypot(*(ins.estimate[on, :2] - ins.truth[on, :2]).T)
    # the inertial filter dead-reckons between fixes: the lower RMS error
    assert float(np.sqrt(np.mean(ins_error**2))) < float(np.sqrt(np.mean(error**2)))


def test_filter_capabilities_are_answers_not_missing_methods() -> None:
    from auv_estimation.filters import make_filter

    cv = make_filter(EkfConfig(process_model="constant_velocity"))
    assert cv.has_current is False and cv.current_ned() is None and cv.health(10.0) == [] and cv.take_events() == []
    assert cv.set_pose(0.0, np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), np.eye(6)) is False
    cv.predict_to(1.0)
    cv.reset()  # the `~/reset` service on the constant-velocity filter (it had no reset before)
    assert cv.time is None and not cv.initialised
    assert rotation_matrix(cv.nav_state().quaternion) == pytest.approx(np.eye(3))
