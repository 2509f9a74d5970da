"""Watchdog core on wrench stamps: trips at the timeout after the last *valid* wrench, resumes."""

from __future__ import annotations

import pytest

from auv_control.watchdog import Watchdog

pytestmark = pytest.mark.unit

NS = 1_000_000_000
STEP = 100_000_000  # 10 Hz


def test_valid_then_invalid_stream_trips_at_the_timeout() -> None:
    dog = Watchdog(0.5)
    states = [dog.update(k * STEP, valid=(k == 0)) for k in range(11)]
    tripped = [s.tripped for s in states]
    assert tripped == [False] * 5 + [True] * 6  # ages 0.0..0.4 hold, 0.5 s and later cut
    assert states[5].age_s == pytest.approx(0.5)
    assert states[10].message == "no valid wrench for 1 s; thrust zero"
    assert not dog.update(11 * STEP, valid=True).tripped  # resumes on the next valid wrench


def test_steady_valid_stream_never_trips() -> None:
    dog = Watchdog(0.5)
    assert not any(dog.update(k * STEP, valid=True).tripped for k in range(100))


def test_isolated_bad_wrenches_below_the_timeout_do_not_trip() -> None:
    dog = Watchdog(0.5)
    pattern = [True, False, False, False, False, True, False, True]
    assert not any(dog.update(k * STEP, valid=v).tripped for k, v in enumerate(pattern))


def test_nothing_valid_yet_is_tripped() -> None:
    dog = Watchdog(0.5)
    state = dog.update(0, valid=False)
    assert state.tripped and state.age_s is None
    assert "no valid wrench received yet" in state.message


def test_stamp_going_back_counts_as_fresh() -> None:
    dog = Watchdog(0.5)
    dog.update(10 * NS, valid=True)
    state = dog.update(NS, valid=False)  # a restarted simulation
    assert not state.tripped and state.age_s == 0.0


def test_other_rates_and_timeouts() -> None:
    dog = Watchdog(0.25)
    dt = 20_000_000  # 50 Hz
    assert not dog.update(0, valid=True).tripped
    first_cut = next(k for k in range(1, 100) if dog.update(k * dt, valid=False).tripped)
    assert first_cut == 13  # the first 50 Hz stamp at or past 0.25 s is 0.26 s


def test_bad_timeouts_are_refused() -> None:
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="timeout"):
            Watchdog(bad)
