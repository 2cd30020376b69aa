"""The player's schedule of bag time at a rate > 0 (nodes/bag_time.PlayClock), free of ROS and of
the wall clock: bag time stands still while paused and the replay resumes where it stopped."""

from __future__ import annotations

import pytest

from sampex_att_ros.nodes.bag_time import PlayClock

S = 1_000_000_000  # ns per second
T0 = 836_179_200 * S


def test_bag_time_is_due_at_its_offset_over_the_rate() -> None:
    clock = PlayClock()
    assert not clock.anchored and clock.due(T0) is None and clock.bag_now(5.0) is None
    clock.anchor(100.0, T0, 2.0)
    assert clock.due(T0) == 100.0
    assert clock.due(T0 + 10 * S) == pytest.approx(105.0)
    assert clock.bag_now(103.0) == T0 + 6 * S


def test_pause_freezes_bag_time_and_resume_continues_from_there() -> None:
    clock = PlayClock()
    clock.anchor(100.0, T0, 1.0)
    clock.pause(104.0)  # 4 s of bag time played
    assert clock.paused and clock.due(T0 + 5 * S) is None
    assert clock.bag_now(104.0) == clock.bag_now(200.0) == T0 + 4 * S  # frozen however long
    clock.pause(150.0)  # already paused: no change
    clock.resume(200.0)
    assert not clock.paused
    assert clock.bag_now(200.0) == T0 + 4 * S
    # the message 1 s of bag time after the pause point is due 1 s after the resume
    assert clock.due(T0 + 5 * S) == pytest.approx(201.0)
    clock.resume(300.0)  # not paused: no change
    assert clock.due(T0 + 5 * S) == pytest.approx(201.0)


def test_paused_before_the_anchor_and_anchored_while_paused() -> None:
    clock = PlayClock()
    clock.pause(1.0)  # start_paused: nothing anchored yet
    clock.resume(2.0)
    assert not clock.anchored and clock.due(T0) is None
    clock.pause(3.0)
    clock.anchor(4.0, T0, 1.0)  # anchored while paused: frozen at the anchor
    assert clock.due(T0) is None and clock.bag_now(50.0) == T0
    clock.resume(60.0)
    assert clock.due(T0) == 60.0 and clock.due(T0 + 2 * S) == pytest.approx(62.0)


def test_rate_must_be_positive() -> None:
    with pytest.raises(ValueError, match="rate must be > 0"):
        PlayClock().anchor(0.0, T0, 0.0)
