"""Controller input policy of the free-running mode: stale inputs hold, fresh ones resume, bad ones refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_common.nav_types import NavState, Reference
from auv_control.staleness import ERROR, OK, WARN, StalenessGate, non_finite

pytestmark = pytest.mark.unit

MS = 1_000_000
S = 1_000_000_000


def gate(**kwargs) -> StalenessGate:
    return StalenessGate(control_period_ns=100 * MS, max_age_ns=300 * MS, future_tolerance_ns=20 * MS, **kwargs)


def fed(now: int = 1 * S) -> StalenessGate:
    g = gate()
    assert g.offer_estimate(now, NavState(), now) == ""
    assert g.offer_reference(now, Reference(), now) == ""
    return g


def test_fresh_inputs_compute_with_the_nominal_dt_first() -> None:
    g = fed()
    tick = g.tick(1 * S + 10 * MS)
    assert tick.compute and tick.level == OK and tick.reason == "" and tick.dt == pytest.approx(0.1)
    assert isinstance(tick.state, NavState) and isinstance(tick.reference, Reference) and tick.resumed


def test_no_input_yet_holds_with_a_warning() -> None:
    g = gate()
    tick = g.tick(0)
    assert not tick.compute and tick.level == WARN and tick.dt == 0.0
    assert tick.reason == "no estimate yet; no reference yet: zero wrench"
    g.offer_estimate(0, NavState(), 0)
    assert g.tick(100 * MS).reason == "no reference yet: zero wrench"


def test_stale_estimate_holds_with_an_error_naming_it_and_its_age() -> None:
    g = fed()
    assert g.tick(1 * S + 300 * MS).compute  # exactly max_age: still fresh
    g.offer_reference(1 * S + 300 * MS, Reference(), 1 * S + 300 * MS)
    tick = g.tick(1 * S + 400 * MS)
    assert not tick.compute and tick.level == ERROR
    assert tick.reason == "estimate stale: 0.400 s old (max 0.300 s): zero wrench"
    assert g.age_s("estimate", 1 * S + 400 * MS) == pytest.approx(0.4)


def test_both_stale_are_both_named() -> None:
    tick = fed().tick(2 * S)
    assert tick.reason == ("estimate stale: 1.000 s old (max 0.300 s); "
                           "reference stale: 1.000 s old (max 0.300 s): zero wrench")


def test_recovers_on_fresh_inputs_and_says_resumed() -> None:
    g = fed()
    assert g.tick(1 * S).compute and not g.tick(1 * S + 100 * MS).resumed
    assert not g.tick(2 * S).compute
    g.offer_estimate(2 * S + 50 * MS, NavState(), 2 * S + 60 * MS)
    assert not g.tick(2 * S + 100 * MS).compute  # the reference is still stale
    g.offer_reference(2 * S + 80 * MS, Reference(), 2 * S + 90 * MS)
    tick = g.tick(2 * S + 200 * MS)
    assert tick.compute and tick.resumed and tick.dt == pytest.approx(0.1)  # nominal after a hold
    assert not g.tick(2 * S + 300 * MS).resumed


def test_dt_from_the_tick_clock_bounded() -> None:
    g = fed()
    times = [1000, 1100, 1205, 1240, 1400, 1600]  # ms: jitter, a double fire, a missed tick
    dts = []
    for t in times:
        now = t * MS
        g.offer_estimate(now, NavState(), now)
        g.offer_reference(now, Reference(), now)
        dts.append(g.tick(now).dt)
    assert dts == pytest.approx([0.1, 0.1, 0.105, 0.05, 0.16, 0.2])  # 35 ms -> 0.05 (min), 200 ms -> max 0.2
    wide = StalenessGate(100 * MS, 300 * MS, min_dt_ns=1 * MS, max_dt_ns=150 * MS)
    wide.offer_estimate(0, NavState(), 0)
    wide.offer_reference(0, Reference(), 0)
    assert [wide.tick(t * MS).dt for t in (0, 2, 250)] == pytest.approx([0.1, 0.002, 0.15])


def test_future_stamps_refused_as_a_clock_mismatch() -> None:
    g = gate()
    reason = g.offer_estimate(1 * S + 50 * MS, NavState(), 1 * S)
    assert reason == ("estimate: stamp 1.050 s is 0.050 s ahead of the clock 1.000 s (tolerance 0.020 s): "
                      "clock mismatch")
    assert g.offer_estimate(1 * S + 20 * MS, NavState(), 1 * S) == ""  # within the tolerance
    assert g.refused["estimate"] == 1


def test_non_finite_inputs_refused_and_the_last_valid_kept() -> None:
    g = fed()
    bad = NavState(position_ned=np.array([0.0, math.nan, 0.0]))
    assert g.offer_estimate(1 * S + 50 * MS, bad, 1 * S + 50 * MS) == "estimate: non-finite position_ned"
    bad_ref = Reference(yaw=math.inf)
    assert g.offer_reference(1 * S + 50 * MS, bad_ref, 1 * S + 50 * MS) == "reference: non-finite yaw"
    tick = g.tick(1 * S + 100 * MS)
    assert tick.compute and np.all(np.isfinite(tick.state.position_ned))
    assert g.tick(1 * S + 301 * MS).reason.startswith("estimate stale: 0.301 s old")  # the NaN never refreshed it


def test_older_or_duplicate_stamps_refused() -> None:
    g = fed()
    assert g.offer_estimate(1 * S, NavState(), 1 * S) == "estimate: stamp 1.000 s duplicate (1.000 s)"
    reason = g.offer_reference(900 * MS, Reference(), 1 * S)
    assert reason == "reference: stamp 0.900 s older than the held one (1.000 s)"
    assert g.refused == {"estimate": 1, "reference": 1}


def test_clock_jump_back_drops_the_inputs() -> None:
    g = fed(5 * S)
    assert g.tick(5 * S).compute
    tick = g.tick(1 * S)
    assert not tick.compute and tick.level == ERROR and tick.reason.startswith("clock jumped back 4.000 s")
    assert g.tick(1 * S + 100 * MS).reason == "no estimate yet; no reference yet: zero wrench"


def test_non_finite_walks_nested_values() -> None:
    assert non_finite(NavState()) == [] and non_finite([1.0, float("nan")]) == ["[1]"]
    assert non_finite(np.array([1, 2])) == [] and non_finite(float("-inf")) == ["value"]


@pytest.mark.parametrize("kwargs", [{"control_period_ns": 0}, {"max_age_ns": 0.3}, {"future_tolerance_ns": -1},
                                    {"min_dt_ns": 0}, {"max_dt_ns": 50 * MS}])
def test_bad_configuration_refused(kwargs) -> None:
    args = {"control_period_ns": 100 * MS, "max_age_ns": 300 * MS, **kwargs}
    with pytest.raises(ValueError):
        StalenessGate(**args)
