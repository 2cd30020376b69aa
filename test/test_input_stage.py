"""The input stage of the time-ordered estimators (core/streams): measurements, the PS-set
model between sets, the stamp checks done once in the Feed."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sampex_att_ros.core.config_fields import Config
from sampex_att_ros.core.streams.feed import EstimatorSpec, Feed, run_batch
from sampex_att_ros.core.streams.measurement import LAYOUTS, Measurement, measurement_columns
from sampex_att_ros.core.streams.ps_interp import PsTrack, interpolate_model
from sampex_att_ros.core.streams.records import FssSamples, PsSets, TamSamples, record_columns


def test_one_time_ps_model_is_the_batch_rule() -> None:
    """PsTrack (plain floats, one time) gives what interpolate_model gives for the sun, field
    and eclipse, at PS stamps, between them, outside them and across a gap; the position
    follows the same linear rule (a stamp equal to a set takes it exactly)."""
    rng = np.random.default_rng(3)
    pt = np.concatenate([np.arange(0.0, 60.0, 6.0), np.arange(200.0, 230.0, 6.0)])  # a 146 s gap
    m = pt.shape[0]
    sun0, b0 = rng.normal(size=(m, 3)), rng.normal(size=(m, 3)) * 3e-5
    r0, ecl = rng.normal(size=(m, 3)) * 7e6, rng.random(m) < 0.3
    track = PsTrack()
    for k in range(m):
        track.append(float(pt[k]), np.concatenate([sun0[k], b0[k], r0[k], [float(ecl[k])]]))
    t = np.concatenate([pt, rng.uniform(-10.0, 240.0, 200), [np.inf]])
    sun, b, ecl_i, valid = interpolate_model(pt, sun0, b0, ecl, t, max_gap_s=60.0)
    for j, tj in enumerate(t):
        got = track.at(float(tj), 60.0)
        assert (got is not None) == bool(valid[j]), tj
        if got is None:
            continue
        np.testing.assert_allclose(got[0], sun[j], rtol=0, atol=1e-15)
        np.testing.assert_allclose(got[1], b[j], rtol=0, atol=1e-20)
        assert got[3] == bool(ecl_i[j])
        hi = int(np.searchsorted(pt, tj))
        if pt[hi] == tj:
            assert got[2] == tuple(r0[hi])
        else:
            w = (tj - pt[hi - 1]) / (pt[hi] - pt[hi - 1])
            np.testing.assert_allclose(got[2], r0[hi - 1] + w * (r0[hi] - r0[hi - 1]), rtol=1e-15, atol=1e-8)
    track.drop_front(3)
    assert len(track) == m - 3 and track.t_s[0] == pt[3] and track.last_t_s == pt[-1]
    np.testing.assert_allclose(track.latest_sun(), sun0[-1] / np.linalg.norm(sun0[-1]), atol=1e-16)


def test_measurement_vectors_follow_the_layouts() -> None:
    """Vectors concatenate the layout's fields; validity needs presence, finite values and
    non-zero directions; a present but bad sample is counted, an absent sun is not."""
    fss = FssSamples(t_s=np.arange(4.0), sun_present=np.array([True, True, False, True]),
                     alpha_rad=np.array([0.1, np.nan, 0.0, 0.2]), beta_rad=np.array([0.3, 0.0, 0.0, 0.4]),
                     sun_body=np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    vec, valid, bad = measurement_columns(LAYOUTS[FssSamples], record_columns(fss))
    assert vec.shape == (4, 5) and vec[0].tolist() == [0.1, 0.3, 0.0, 1.0, 0.0]
    assert valid.tolist() == [True, False, False, False] and bad == 2
    tam = TamSamples(t_s=np.arange(2.0), b_body_T=np.array([[1e-5, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    vec, valid, bad = measurement_columns(LAYOUTS[TamSamples], record_columns(tam))
    assert vec.shape == (2, 3) and valid.tolist() == [True, False] and bad == 1


@dataclass(frozen=True)
class _NoConfig(Config):
    pass


class _Recorder:
    """A time-ordered core that records what it is handed and emits each TAM vector."""

    def __init__(self, config: _NoConfig) -> None:
        self.calls: list[tuple[str, Any]] = []
        self._out: list[float] = []

    def predict(self, t_s: float) -> None:
        self.calls.append(("predict", t_s))

    def correct(self, m: Measurement) -> None:
        self.calls.append(("correct", m))
        if m.source == "tam" and m.valid:
            self._out.append(m.t_s)

    def take(self) -> dict[str, Any]:
        out, self._out = self._out, []
        if not out:
            return {}
        return {"tam_copy": TamSamples(t_s=np.array(out), b_body_T=np.zeros((len(out), 3)))}

    def flush(self) -> dict[str, Any]:
        return self.take()

    @property
    def counters(self) -> dict[str, float]:
        return {}

    @property
    def pending(self) -> int:
        return 0


SPEC = EstimatorSpec(
    name="recorder_core", description="records its measurements", inputs=("ps", "tam"),
    outputs=("tam_copy",), config=_NoConfig, build=_Recorder,
    concat=lambda name, parts: parts, ordering="time", records={"ps": PsSets, "tam": TamSamples})


def _tam(t: list[float]) -> TamSamples:
    return TamSamples(t_s=np.array(t), b_body_T=np.tile([1e-5, 0.0, 0.0], (len(t), 1)))


def _ps(t: list[float]) -> PsSets:
    n = len(t)
    return PsSets(t_s=np.array(t), sequence=np.arange(n), r_gei_m=np.tile([7e6, 0.0, 0.0], (n, 1)),
                  v_gei_mps=np.zeros((n, 3)), lat_rad=np.zeros(n), lon_rad=np.zeros(n), alt_m=np.zeros(n),
                  b_model_gei_T=np.tile([1e-5, 0.0, 0.0], (n, 1)), sun_gei=np.tile([0.0, 1.0, 0.0], (n, 1)),
                  in_eclipse=np.zeros(n, dtype=bool))


def test_feed_checks_stamps_once_and_delivers_in_time_order() -> None:
    """Duplicate, out-of-order and non-finite stamps are dropped and counted by the Feed; the
    core gets predict(t) then correct(m) for every other sample, in time order across its
    inputs (equal stamps in the order of ``inputs``), whatever the arrival interleaving."""
    feed = Feed(SPEC)
    feed.add("tam", _tam([1.0, 2.0, 2.0, 1.5, math.nan, 4.0]))
    feed.add("ps", _ps([0.0, 2.0, 3.0, 3.0, 6.0]))
    feed.flush()
    core: _Recorder = feed.estimator
    got = [(c[1].source, c[1].t_s) for c in core.calls if c[0] == "correct"]
    assert got == [("ps", 0.0), ("tam", 1.0), ("ps", 2.0), ("tam", 2.0), ("ps", 3.0), ("tam", 4.0),
                   ("ps", 6.0)]
    assert [c[1] for c in core.calls[0::2]] == [t for _, t in got]
    assert {c[0] for c in core.calls[0::2]} == {"predict"}
    c = feed.counters
    assert (c["tam_received"], c["tam_dropped_duplicate"], c["tam_dropped_out_of_order"],
            c["tam_dropped_bad_stamp"], c["ps_dropped_duplicate"]) == (6, 1, 1, 1, 1)
    out, _ = run_batch(SPEC, {"tam": _tam([1.0, 2.0, 2.0, 4.0]), "ps": _ps([0.0, 5.0])})
    assert [p.t_s.tolist() for p in out["tam_copy"]] == [[1.0, 2.0, 4.0]]
