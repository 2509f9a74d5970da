"""The lockstep join rules: by stamp, first valid wins, nothing injected can shift a later step."""

from __future__ import annotations

import pytest

from auv_common.lockstep import (
    ManifestJoin,
    StepJoin,
    decode_manifest,
    encode_manifest,
    fusion_order,
    step_ns_from_rate,
)

pytestmark = pytest.mark.unit

STEP = 100_000_000
IMU, DVL = "/imu", "/dvl"


def test_step_grid_matches_the_simulator_clock() -> None:
    assert step_ns_from_rate(10.0) == STEP
    assert step_ns_from_rate(3.0) == 333_333_333
    with pytest.raises(ValueError):
        step_ns_from_rate(0.0)


def test_step_join_keeps_the_first_valid_message_per_input_and_refuses_the_rest() -> None:
    join = StepJoin(("odom", "ref"), STEP)
    assert "stale" in join.offer("odom", -STEP, "old")
    assert "not the awaited step" in join.offer("odom", STEP, "future")
    assert join.offer("odom", 0, "nan", problem="non-finite x") == "non-finite x"
    assert join.grace_due() and not join.complete()
    assert join.offer("odom", 0, "good") == ""
    assert not join.grace_due()  # the invalid input came valid after all
    assert "duplicate" in join.offer("odom", 0, "second")
    assert join.offer("ref", 0, "ref0") == ""
    assert join.complete()
    t_ns, inputs = join.take()
    assert t_ns == 0 and inputs == {"odom": "good", "ref": "ref0"}
    # The next step is t_1; the late duplicate of t_0 is now stale.
    assert "stale" in join.offer("ref", 0, "late")
    assert join.expected_ns == STEP


def test_an_invalid_message_after_the_valid_one_changes_nothing() -> None:
    join = StepJoin(("odom", "ref"), STEP)
    join.offer("odom", 0, "good")
    assert join.offer("odom", 0, "nan", problem="non-finite") == "non-finite"
    assert not join.grace_due()  # odom is held: no reason to give anything up
    join.offer("ref", 0, "ref0")
    assert join.take()[1]["odom"] == "good"


def test_giving_up_an_invalid_input_still_waits_for_the_missing_valid_ones() -> None:
    join = StepJoin(("odom", "ref"), STEP)
    join.offer("odom", 0, "nan", problem="non-finite")
    assert join.give_up_invalid() == ["odom"]
    assert not join.complete() and join.missing() == ["ref"]
    assert "duplicate" in join.offer("odom", 0, "too late")  # given up: the step's odom is settled
    join.offer("ref", 0, "ref0")
    assert join.take()[1] == {"odom": None, "ref": "ref0"}


def test_manifest_round_trip_and_malformed_entries() -> None:
    listed = {IMU: (10, 20), DVL: ()}
    values = encode_manifest(listed)
    assert decode_manifest(values, (IMU, DVL)) == listed
    assert decode_manifest({}, (IMU,)) == {IMU: ()}
    with pytest.raises(ValueError, match="integer stamps"):
        decode_manifest({IMU: "1 x"}, (IMU,))
    with pytest.raises(ValueError, match="twice"):
        decode_manifest({IMU: "1 1"}, (IMU,))


def test_fusion_order_is_by_stamp_then_topic_rank() -> None:
    order = fusion_order({DVL: (20,), IMU: (10, 20)}, (IMU, DVL))
    assert order == [(10, 0, IMU), (20, 0, IMU), (20, 1, DVL)]


def test_manifest_join_matches_samples_by_stamp_in_any_arrival_order() -> None:
    join = ManifestJoin((IMU, DVL), STEP)
    # Step 0 lists IMU at 0 and DVL at 0; an extra IMU sample with another stamp arrives first.
    assert join.offer_sample(IMU, -5 * STEP, "delayed-or-stale") == ""  # unknown until the manifest
    assert join.offer_sample(DVL, 0, "dvl0") == ""
    assert "after the awaited step" in join.offer_sample(IMU, STEP, "future")
    reasons = join.offer_manifest(0, {IMU: (0,), DVL: (0,)})
    assert len(reasons) == 1 and "not in the manifest" in reasons[0]
    assert not join.complete() and join.missing() == [f"{IMU}@0.000 s"]
    assert "not in the manifest" in join.offer_sample(IMU, 50, "unlisted")
    assert join.offer_sample(IMU, 0, "imu0") == ""
    assert "duplicate" in join.offer_sample(IMU, 0, "copy")
    assert "duplicate manifest" in join.offer_manifest(0, {IMU: (0,)})[0]
    assert join.complete()
    t_ns, batch = join.take()
    assert t_ns == 0 and batch == [(0, IMU, "imu0"), (0, DVL, "dvl0")]
    assert "stale" in join.offer_manifest(0, {})[0]


def test_manifest_join_waits_for_a_valid_sample_and_can_give_up_on_it() -> None:
    join = ManifestJoin((IMU, DVL), STEP)
    assert join.offer_sample(IMU, 0, "nan", problem="non-finite") == "non-finite"
    assert not join.grace_due()  # no manifest yet: it may not even be listed
    join.offer_manifest(0, {IMU: (0,), DVL: ()})
    assert join.grace_due() and not join.complete()
    assert join.give_up_invalid() == [f"{IMU}@0.000 s"]
    assert join.complete()
    assert join.take()[1] == []


def test_manifest_join_bounds_its_buffer() -> None:
    join = ManifestJoin((IMU,), STEP, max_buffered=3)
    for k in range(3):
        assert join.offer_sample(IMU, -k, f"s{k}") == ""
    assert "more than 3" in join.offer_sample(IMU, -10, "flood")
