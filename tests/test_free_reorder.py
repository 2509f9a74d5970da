"""Reorder buffer of the free-running estimator: lockstep order, late/duplicate/future refusals, bounds."""

from __future__ import annotations

import random

import pytest
from free_streams import RANK, lockstep_order, straight_run

from auv_common.topics import SENSOR_KEYS
from auv_estimation.reorder import ReorderBuffer
from auv_estimation.sensor_messages import DVL, IMU, PRESSURE, USBL

pytestmark = pytest.mark.unit

MS = 1_000_000


def feed(buffer: ReorderBuffer, arrivals) -> list[tuple[int, str]]:
    released = []
    for d in arrivals:
        reason, out = buffer.offer(d.topic, d.stamp_ns, d.sample)
        assert reason == ""
        released += [(r.stamp_ns, r.topic) for r in out]
    return released + [(r.stamp_ns, r.topic) for r in buffer.flush()]


def keys(stream) -> list[tuple[int, str]]:
    return [(d.stamp_ns, d.topic) for d in stream]


def test_recorded_order_releases_the_lockstep_fusion_order() -> None:
    stream = straight_run(20.0, usbl_delay=0.05)
    assert sum(d.topic == USBL for d in stream) == 20  # the ping at 20 s is delivered after the end
    assert len(stream) == 1001 + 101 + 201 + 20
    lockstep = keys(lockstep_order(stream))
    assert keys(stream) != lockstep  # the delayed fixes really arrive out of stamp order
    assert feed(ReorderBuffer(SENSOR_KEYS, 50 * MS), stream) == lockstep


def test_jittered_arrivals_within_the_window_release_the_lockstep_order() -> None:
    """Each sample up to 30 ms late on top of the 50 ms USBL delay: 80 ms lag, 100 ms window."""
    stream = straight_run(20.0, usbl_delay=0.05)
    rng = random.Random(5)
    arrivals = sorted(stream, key=lambda d: d.delivered_ns + rng.randrange(30 * MS))
    assert sum(a is not b for a, b in zip(arrivals, stream, strict=True)) > 400  # shuffled for real
    assert feed(ReorderBuffer(SENSOR_KEYS, 100 * MS), arrivals) == keys(lockstep_order(stream))


def test_delay_beyond_a_control_step_is_fused_at_its_stamp_not_lockstep_late() -> None:
    """A 0.25 s USBL: the lockstep fuses it 0.2 s late into the current state, the buffer in stamp order."""
    stream = straight_run(5.0, usbl_delay=0.25)
    released = feed(ReorderBuffer(SENSOR_KEYS, 300 * MS), stream)
    assert released == sorted(keys(stream), key=lambda k: (k[0], RANK[k[1]]))
    assert released != keys(lockstep_order(stream))
    # the same stream with a window shorter than the delay: every fix refused as late, nothing else
    buffer = ReorderBuffer(SENSOR_KEYS, 50 * MS)
    reasons = [(d.topic, buffer.offer(d.topic, d.stamp_ns, None)[0]) for d in stream]
    assert [t for t, r in reasons if r] == [USBL] * 5 and all("late" in r for t, r in reasons if r)
    assert buffer.refused["late"] == 5


def test_late_sample_refused_with_its_lateness() -> None:
    b = ReorderBuffer(SENSOR_KEYS, 50 * MS)
    b.offer(IMU, 1000 * MS, "a")
    assert b.offer(IMU, 1100 * MS, "b")[1][0].stamp_ns == 1000 * MS  # 1.000 released, watermark 1.050
    reason, out = b.offer(DVL, 1040 * MS, "late")
    assert out == [] and reason.startswith("late: stamp 1.040 s is 0.010 s before")
    assert b.offer(DVL, 1050 * MS, "on the watermark")[0] == ""  # exactly the window: not late
    assert b.refused["late"] == 1


def test_equal_stamps_come_out_in_topic_rank_order() -> None:
    b = ReorderBuffer(SENSOR_KEYS, 50 * MS)
    for topic in (USBL, PRESSURE, IMU, DVL):
        assert b.offer(topic, 500 * MS, topic)[0] == ""
    assert [r.topic for r in b.flush()] == [IMU, DVL, PRESSURE, USBL]


def test_duplicates_refused_held_or_released() -> None:
    b = ReorderBuffer(SENSOR_KEYS, 50 * MS)
    b.offer(IMU, 100 * MS, 1)
    assert b.offer(IMU, 100 * MS, 2)[0] == "duplicate sample at 0.100 s"
    b.offer(IMU, 200 * MS, 3)  # releases 0.100
    assert b.offer(IMU, 100 * MS, 4)[0] == "duplicate sample at 0.100 s"
    assert b.offer(DVL, 100 * MS, 5)[0].startswith("late")  # another topic at that stamp is just late
    assert b.refused == {"late": 1, "duplicate": 2, "future": 0, "invalid": 0}
    assert [r.sample for r in b.flush()] == [3]


def test_invalid_sample_does_not_take_the_slot_of_the_genuine_one() -> None:
    b = ReorderBuffer(SENSOR_KEYS, 50 * MS)
    assert b.offer(DVL, 100 * MS, "nan", problem="non-finite velocity") == ("non-finite velocity", [])
    assert b.offer(DVL, 100 * MS, "good")[0] == ""
    assert b.offer(DVL, 200.5, "x")[0] == "stamp 200.5 is not integer nanoseconds"
    assert [r.sample for r in b.flush()] == ["good"] and b.refused["invalid"] == 2


def test_future_stamps_refused_against_the_clock() -> None:
    b = ReorderBuffer(SENSOR_KEYS, 50 * MS, future_tolerance_ns=20 * MS)
    reason, _ = b.offer(IMU, 1100 * MS, "ahead", now_ns=1000 * MS)
    assert reason == "stamp 1.100 s is 0.100 s ahead of the clock 1.000 s (tolerance 0.020 s): clock mismatch"
    assert b.offer(IMU, 1020 * MS, "within", now_ns=1000 * MS)[0] == ""
    assert b.newest_ns == 1020 * MS  # the refused stamp never moved the horizon


def test_quiet_stream_drains_on_the_clock() -> None:
    b = ReorderBuffer(SENSOR_KEYS, 50 * MS)
    b.offer(USBL, 1000 * MS, "fix")
    assert b.release_due() == [] and len(b) == 1  # no newer stamp, no clock: held
    assert b.release_due(now_ns=1050 * MS) == []  # exactly one window: still held
    assert [r.sample for r in b.release_due(now_ns=1051 * MS)] == ["fix"]
    assert b.safe_ns == 1001 * MS


def test_non_monotonic_flood_is_bounded_and_released_in_order() -> None:
    rng = random.Random(11)
    b = ReorderBuffer(SENSOR_KEYS, 10_000 * MS, max_held=8)  # a window the flood cannot pass
    released, refused, held_max = [], 0, 0
    for i in range(2000):
        topic = SENSOR_KEYS[i % 5]
        reason, out = b.offer(topic, rng.randrange(0, 5_000) * MS, i)
        refused += reason != ""
        released += [(r.stamp_ns, RANK[r.topic]) for r in out]
        held_max = max(held_max, len(b))
    released += [(r.stamp_ns, RANK[r.topic]) for r in b.flush()]
    assert held_max == 8
    assert released == sorted(released)  # never out of order, whatever came in
    assert len(released) + refused == 2000 and b.overflow_released == len(released) - 8
    assert refused == sum(b.refused.values()) and b.refused["late"] > 1000


def test_flush_releases_everything_and_closes_the_past() -> None:
    b = ReorderBuffer(SENSOR_KEYS, 50 * MS)
    for t in (30, 10, 20):
        b.offer(IMU, t * MS, t)
    assert [r.sample for r in b.flush()] == [10, 20, 30] and len(b) == 0
    assert b.offer(DVL, 30 * MS, "same stamp after flush")[0].startswith("late")
    assert b.offer(DVL, 31 * MS, "later")[0] == ""


@pytest.mark.parametrize("kwargs", [{"window_ns": -1}, {"window_ns": 0.05}, {"max_held": 0},
                                    {"future_tolerance_ns": -1}, {"topics": (IMU, IMU)}])
def test_bad_configuration_refused(kwargs) -> None:
    args = {"topics": SENSOR_KEYS, **kwargs}
    with pytest.raises(ValueError):
        ReorderBuffer(**args)


def test_unknown_topic_is_a_programming_error() -> None:
    with pytest.raises(KeyError):
        ReorderBuffer(SENSOR_KEYS).offer("/auv/unknown", 0, None)
