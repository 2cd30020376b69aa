"""The replay progress accounting (commands/progress.py), against hand-computed values."""

from __future__ import annotations

import io

import pytest

from sampex_att_ros.commands.progress import ReplayProgress, progress_wanted


def test_replayed_time_rate_and_backlog() -> None:
    p = ReplayProgress(start_ns=1_000_000_000, end_ns=101_000_000_000)  # 100 s of bag time
    assert p.span_s == 100.0 and p.replayed_s == 0.0
    p.on_status(11_000_000_000, {"/a": 10, "/b": 5}, wall_s=0.0)
    assert p.replayed_s == 10.0
    assert p.msgs_per_s == 0.0  # no rate before a second of wall time
    p.on_status(21_000_000_000, {"/a": 40, "/b": 25}, wall_s=2.0)
    assert p.msgs_per_s == pytest.approx((65 - 15) / 2.0)
    p.on_ack("rtsf", {"/a": 30, "/b": 25})
    p.on_ack("recorder", {"/a": 40, "/b": 20, "/rtsf/state": 7})  # an output topic: no backlog
    assert p.backlog() == {"recorder": 5, "rtsf": 10}
    assert p.describe() == "25 msg/s; backlog recorder 5, rtsf 10"
    p.on_status(200_000_000_000, {"/a": 40, "/b": 25}, wall_s=3.5)  # past the end: clipped
    assert p.replayed_s == 100.0


def test_progress_wanted() -> None:
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    assert progress_wanted("auto", Tty()) and not progress_wanted("auto", io.StringIO())
    assert progress_wanted("on", io.StringIO()) and not progress_wanted("off", Tty())
