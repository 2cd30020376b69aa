"""The onboard ACS attitude: TRIAD with coast-mode gating and the AS-set rule.

Per magnetometer (TAM) sample the SAMPEX ACS (seed 000 sections 2-4, 6):

1. takes the body sunline measured by the fine sun sensor.  When the sun is not
   measured and the PS sets say eclipse, it uses the *last measured* body
   sunline (seed 000 section 4: "in eclipse so that the sun sensor was not
   measuring the sunline"; section 2), at most ``sun_hold_max_s`` old.  In
   sunlight without a measurement (sun outside the field of view, FSS silent)
   it does not reuse an old sunline (beyond ``sun_hold_sunlit_s``, default 0):
   it coasts with reason NO_SUN;
2. computes the angle between the *modelled* sunline and the *modelled* field
   and coasts (no update, no AS set) when it is < 5 deg or > 175 deg in sunlight,
   < 40 deg or > 140 deg in eclipse (seed 000 section 4; the PS eclipse flag
   decides; all parameters);
3. otherwise solves TRIAD, sunline first, field second (seed 000 section 2;
   :func:`sampex_att_ros.core.kit.triad.triad_q`);
4. issues an AS set when the inertial attitude has changed by 1 deg since the
   last one (seed 000 section 3), or, in spin mode, "once every six seconds
   (sometimes a bit less)" (seed 000 section 6): at a sample where the next
   expected sample would leave more than ``spin_interval_s`` since the last AS
   set.  Spin mode is a parameter or detected, with hysteresis, from the
   rotation rate between successive solutions (:meth:`AcsProcessor._emission`).

:class:`AcsProcessor` is incremental: it keeps its state (held sunline, last
solution, last AS set, spin state, latest stamp) across calls, so feeding a
day in any chunking gives identical outputs.  The streaming pairing (:mod:`.stream`, whose
:func:`~.stream.acs_from_streams` is the batch path) and the ``acs_triad`` node use the
same object.  :func:`sun_hold_limit_s` and :func:`coast_gated` are the rules of steps 1
and 2 on their own; the simulator's onboard ACS applies them too.

Bad input never raises: samples with a non-finite stamp, a duplicate or
out-of-order stamp (not later than the latest accepted one), or an implausible
forward time jump (:mod:`.stamps`) are *dropped* (``dropped`` row, reason
BAD_INPUT); samples with a non-finite or zero field or model vector get reason
BAD_INPUT, samples without PS coverage reason NO_EPHEMERIS (before the first
PS set this is counted as ``waiting_for_ephemeris``, not as a fault); each is
counted in :attr:`AcsProcessor.counters`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sampex_att_ros.core.acs.config import (
    REASON_BAD_INPUT,
    REASON_NO_EPHEMERIS,
    REASON_NO_SUN,
    REASON_NONE,
    REASON_SUN_B_ECLIPSE,
    REASON_SUN_B_SUNLIT,
    SPIN_RATE_MARGIN_DEG,
    AcsConfig,
)
from sampex_att_ros.core.arrays import BoolArray, FloatArray
from sampex_att_ros.core.errors import CoreError
from sampex_att_ros.core.kit.as_rule import as_set_rule
from sampex_att_ros.core.kit.triad import sun_b_angle_rad, triad_q
from sampex_att_ros.core.streams.ps_interp import increasing_mask
from sampex_att_ros.core.streams.records import AsSets, Shapes, _Stream

__all__ = [
    "AcsOutput",
    "AcsProcessor",
    "coast_gated",
    "sun_hold_limit_s",
]

#: Reasons that are coast mode proper (seed 000 section 4), as opposed to missing data.
SUN_B_REASONS = (REASON_SUN_B_SUNLIT, REASON_SUN_B_ECLIPSE)
#: The last AS set's quaternion before the first one (kit.as_rule: NaN, none).
_NO_AS_SET = (np.nan, np.nan, np.nan, np.nan)


@dataclass(frozen=True)
class AcsOutput(_Stream):
    """ACS result per TAM sample (N rows, aligned with the input).

    ``q_gei_body`` (N, 4) (x, y, z, w), NaN rows where there is no solution;
    ``coast`` (N,) true where there is no solution; ``reason`` (N,) uint8
    (REASON_*); ``sun_b_angle_rad`` (N,) modelled sun-B angle (NaN without a
    model); ``in_eclipse`` (N,) the PS sets say eclipse; ``emit`` (N,) an AS set
    is issued; ``spin`` (N,) spin-mode AS rule in force; ``dropped`` (N,) the
    sample was rejected for its stamp (non-finite, duplicate, out of order, time
    jump); ``sun_measured`` (N,) the FSS measured the sunline at this sample
    (otherwise a held one, or none, was used).
    """

    t_s: FloatArray
    q_gei_body: FloatArray
    coast: BoolArray
    reason: NDArray[np.uint8]
    sun_b_angle_rad: FloatArray
    in_eclipse: BoolArray
    emit: BoolArray
    spin: BoolArray
    dropped: BoolArray
    sun_measured: BoolArray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    trailing: ClassVar[Shapes] = {"q_gei_body": (4,)}

    @property
    def coast_sun_b(self) -> BoolArray:
        """(N,) coast mode proper: gated on the sun-B angle (reasons SUN_B_SUNLIT/ECLIPSE)."""
        return np.asarray(np.isin(self.reason, SUN_B_REASONS))

    def as_sets(self) -> AsSets:
        """The emitted quaternions as AS sets."""
        return AsSets(t_s=self.t_s[self.emit].copy(), q_gei_body=self.q_gei_body[self.emit].copy())


def sun_hold_limit_s(in_eclipse: ArrayLike, config: AcsConfig) -> FloatArray:
    """How long (s) a measured body sunline may be used after it was measured (step 1):
    ``sun_hold_max_s`` where the PS sets say eclipse, else ``sun_hold_sunlit_s``; (N,)."""
    return np.asarray(np.where(in_eclipse, config.sun_hold_max_s, config.sun_hold_sunlit_s),
                      dtype=np.float64)


def coast_gated(sun_b_rad: ArrayLike, in_eclipse: ArrayLike, config: AcsConfig) -> BoolArray:
    """Coast gate of step 2 (seed 000 section 4), (N,): the modelled sun-B angle ``sun_b_rad``
    (N,) rad within ``coast_eclipse_deg`` (eclipse by the PS sets) or ``coast_sunlit_deg``
    of co- or anti-alignment, when gating is enabled; false where the angle is NaN."""
    angle = np.asarray(sun_b_rad, dtype=np.float64)
    lim = np.where(in_eclipse, math.radians(config.coast_eclipse_deg),
                   math.radians(config.coast_sunlit_deg))
    with np.errstate(invalid="ignore"):
        return np.asarray(config.gating_enabled & ((angle < lim) | (angle > math.pi - lim)))


def _ok_vectors(v: FloatArray) -> BoolArray:
    return np.asarray(np.all(np.isfinite(v), axis=1) & np.any(v != 0.0, axis=1))


class AcsProcessor:
    """Incremental onboard ACS over TAM samples already paired with sun and model.

    ``process(...)`` takes a chunk of samples in arrival order and returns their
    :class:`AcsOutput`; the state carries over to the next chunk.
    """

    def __init__(self, config: AcsConfig | None = None) -> None:
        self.config = config if config is not None else AcsConfig()
        self._last_t = -math.inf          # latest accepted stamp
        self._held_sun: FloatArray | None = None
        self._held_sun_t = -math.inf
        # previous solution: stamp, quaternion, its sun-B angle is near the coast gate
        self._prev_sol: tuple[float, tuple[float, ...], bool] | None = None
        self._last_as: tuple[float, tuple[float, ...]] | None = None
        self._spin = self.config.spin_mode == "spin"
        self._model_seen = False          # a sample with a valid model was processed
        self._counts: dict[str, float] = {
            "samples": 0, "solutions": 0, "as_sets": 0, "coast_samples": 0, "coast_time_s": 0.0,
            "coast_sun_b_samples": 0,
            "dropped_duplicate": 0, "dropped_out_of_order": 0, "dropped_bad_stamp": 0,
            "dropped_time_jump": 0,
            "rejected_bad_field": 0, "rejected_bad_model": 0, "rejected_bad_sunline": 0,
            "rejected_degenerate_pair": 0,
            "waiting_for_ephemeris": 0, "no_ephemeris": 0,
            "no_sun": 0, "coast_sunlit": 0, "coast_eclipse": 0,
        }

    @property
    def counters(self) -> dict[str, float]:
        """Running counts (a copy): samples, solutions, as_sets, coast time, rejects by cause."""
        return dict(self._counts)

    @property
    def last_t_s(self) -> float:
        """Latest accepted TAM stamp (-inf before the first)."""
        return self._last_t

    def process(
        self,
        *,
        t_s: ArrayLike,
        sun_body: ArrayLike,
        sun_present: ArrayLike,
        b_body_T: ArrayLike,
        sun_model_gei: ArrayLike,
        b_model_gei_T: ArrayLike,
        in_eclipse: ArrayLike,
        model_valid: ArrayLike | None = None,
        ephemeris_started: ArrayLike | None = None,
        time_jump: ArrayLike | None = None,
    ) -> AcsOutput:
        """ACS outputs for a chunk of N samples (arrays aligned per sample, arrival order).

        ``t_s`` (N,) s UTC; ``sun_body`` (N, 3) FSS body sunline (any value where
        ``sun_present`` (N,) is false); ``b_body_T`` (N, 3) TAM field, T, body;
        ``sun_model_gei`` (N, 3) modelled sunline; ``b_model_gei_T`` (N, 3) modelled
        field, T, gei; ``in_eclipse`` (N,) from the PS sets; ``model_valid`` (N,)
        optional (false: no ephemeris at this time).  Seed 000 sections 2-4 and 6.
        ``ephemeris_started`` (N,): a PS set at or before the sample exists (an
        invalid model before that counts as ``waiting_for_ephemeris``; None: a
        valid model was seen before).  ``time_jump`` (N,): the stamp failed the
        time-jump rule of :mod:`.stamps` (the caller applies it; None: none did).
        """
        cfg = self.config
        t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
        n = t.shape[0]
        sb = _stack(sun_body, n, "sun_body")
        bb = _stack(b_body_T, n, "b_body_T")
        sm = _stack(sun_model_gei, n, "sun_model_gei")
        bm = _stack(b_model_gei_T, n, "b_model_gei_T")
        present = _flags(sun_present, n, "sun_present")
        ps_ecl = _flags(in_eclipse, n, "in_eclipse")
        mvalid = np.ones(n, dtype=bool) if model_valid is None else _flags(model_valid, n, "model_valid")
        jumped = np.zeros(n, dtype=bool) if time_jump is None else _flags(time_jump, n, "time_jump")

        keep, dup, ooo = increasing_mask(np.where(jumped, np.nan, t), after=self._last_t)
        c = self._counts
        c["samples"] += n
        c["dropped_duplicate"] += int(np.count_nonzero(dup))
        c["dropped_out_of_order"] += int(np.count_nonzero(ooo))
        c["dropped_bad_stamp"] += int(np.count_nonzero(~np.isfinite(t)))
        c["dropped_time_jump"] += int(np.count_nonzero(jumped & np.isfinite(t)))

        # 1. measured, or in eclipse held, body sunline (seed 000 sections 2 and 4).
        sun_ok = _ok_vectors(sb)
        c["rejected_bad_sunline"] += int(np.count_nonzero(keep & present & ~sun_ok))
        measured = keep & present & sun_ok
        idx = np.where(measured, np.arange(n), -1)
        last = np.maximum.accumulate(idx) if n else idx
        sun_use = np.full((n, 3), np.nan)
        sun_t = np.full(n, -np.inf)
        have = last >= 0
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = sb / np.linalg.norm(sb, axis=1, keepdims=True)
        sun_use[have] = unit[last[have]]
        sun_t[have] = t[last[have]]
        if self._held_sun is not None:
            sun_use[~have] = self._held_sun
            sun_t[~have] = self._held_sun_t
        hold_limit = sun_hold_limit_s(ps_ecl, cfg)
        with np.errstate(invalid="ignore"):
            has_sun = measured | (np.isfinite(sun_t) & (t - sun_t <= hold_limit))

        # 2. coast gating on the modelled sun-B angle, the gate by the PS eclipse flag
        # (seed 000 section 4).
        vec_ok = _ok_vectors(sm) & _ok_vectors(bm)
        model_ok = mvalid & vec_ok
        angle = np.where(model_ok & keep, sun_b_angle_rad(sm, bm), np.nan)
        gated = coast_gated(angle, ps_ecl, cfg)
        field_ok = _ok_vectors(bb)

        reason = np.zeros(n, dtype=np.uint8)
        reason[gated & ps_ecl] = REASON_SUN_B_ECLIPSE
        reason[gated & ~ps_ecl] = REASON_SUN_B_SUNLIT
        reason[~has_sun] = REASON_NO_SUN
        reason[~mvalid] = REASON_NO_EPHEMERIS
        reason[~field_ok | (mvalid & ~vec_ok) | ~keep] = REASON_BAD_INPUT
        c["rejected_bad_field"] += int(np.count_nonzero(keep & ~field_ok))
        c["rejected_bad_model"] += int(np.count_nonzero(keep & field_ok & mvalid & ~vec_ok))
        no_eph = keep & field_ok & ~mvalid
        if ephemeris_started is None:
            seen = np.logical_or.accumulate(keep & mvalid) if n else np.zeros(0, dtype=bool)
            started = seen | self._model_seen
        else:
            started = _flags(ephemeris_started, n, "ephemeris_started")
        c["waiting_for_ephemeris"] += int(np.count_nonzero(no_eph & ~started))
        c["no_ephemeris"] += int(np.count_nonzero(no_eph & started))
        live = keep & field_ok & model_ok
        c["no_sun"] += int(np.count_nonzero(live & ~has_sun))
        c["coast_sunlit"] += int(np.count_nonzero(live & has_sun & gated & ~ps_ecl))
        c["coast_eclipse"] += int(np.count_nonzero(live & has_sun & gated & ps_ecl))

        # 3. TRIAD, sunline first (seed 000 section 2).
        q = np.full((n, 4), np.nan)
        solve = np.flatnonzero(reason == REASON_NONE)
        if solve.size:
            q[solve] = triad_q(sun_body=sun_use[solve], b_body=bb[solve],
                               sun_ref=sm[solve], b_ref=bm[solve])
        bad_solution = (reason == REASON_NONE) & ~np.all(np.isfinite(q), axis=1)
        reason[bad_solution] = REASON_BAD_INPUT  # degenerate measured pair (s_b parallel to b_b)
        c["rejected_degenerate_pair"] += int(np.count_nonzero(bad_solution))
        coast = reason != REASON_NONE

        # 4. AS-set rule and spin detection, sequential over accepted samples.
        emit = np.zeros(n, dtype=bool)
        spin = np.zeros(n, dtype=bool)
        kept_idx = np.flatnonzero(keep)
        prev_kept_t = np.concatenate([[self._last_t], t[kept_idx]])[:-1]
        dt_kept = t[kept_idx] - prev_kept_t
        coast_dt = np.where(coast[kept_idx] & (dt_kept <= cfg.ps_max_gap_s), dt_kept, 0.0)
        c["coast_time_s"] += float(np.sum(coast_dt))
        c["coast_samples"] += int(np.count_nonzero(coast[kept_idx]))
        c["coast_sun_b_samples"] += int(np.count_nonzero(np.isin(reason[kept_idx], SUN_B_REASONS)))
        self._emission(t, q, coast, kept_idx, dt_kept, emit, spin, angle)

        if kept_idx.size:
            self._last_t = float(t[kept_idx[-1]])
        if np.any(measured):
            j = int(np.flatnonzero(measured)[-1])
            self._held_sun = unit[j].copy()
            self._held_sun_t = float(t[j])
        self._model_seen = self._model_seen or bool(np.any(keep & mvalid))
        c["solutions"] += int(np.count_nonzero(~coast))
        c["as_sets"] += int(np.count_nonzero(emit))
        return AcsOutput(t_s=t.copy(), q_gei_body=q, coast=coast, reason=reason,
                         sun_b_angle_rad=np.asarray(angle, dtype=np.float64), in_eclipse=ps_ecl & keep,
                         emit=emit, spin=spin, dropped=~keep, sun_measured=measured)

    def _emission(
        self, t: FloatArray, q: FloatArray, coast: BoolArray, kept_idx: NDArray[np.intp],
        dt_kept: FloatArray, emit: BoolArray, spin: BoolArray, angle: FloatArray,
    ) -> None:
        """Spin detection (vectorised) and the AS rule (seed 000 sections 3 and 6).

        Spin state ("auto"), with hysteresis: after each solution, the rotation rate
        from the previous solution (if at most ``spin_detect_max_gap_s`` earlier) enters
        spin mode when above ``spin_rate_threshold_rps`` (rad/s) and leaves it when below
        ``spin_exit_fraction`` times that; in between, or without a rate, the state
        carries over.  A rate is ignored when either solution's modelled sun-B angle is
        within ``SPIN_RATE_MARGIN_DEG`` of the sunlit coast gate (below
        ``coast_sunlit_deg`` + 10 deg or above 180 minus that): near co-alignment the
        TRIAD noise (~1/sin(sun-B)) would fake a rate.  The state is the last decisive
        rate's verdict, a forward fill, so any chunking gives the same states.  The AS
        rule depends on the last AS set, so it is sequential
        (:func:`~sampex_att_ros.core.kit.as_rule.as_set_rule`).
        """
        cfg = self.config
        kept_sol = ~coast[kept_idx]
        sol = kept_idx[kept_sol]
        m = sol.size
        # -- spin state per solution
        margin = math.radians(cfg.coast_sunlit_deg + SPIN_RATE_MARGIN_DEG)
        with np.errstate(invalid="ignore"):
            near_gate = ~((angle[sol] >= margin) & (angle[sol] <= math.pi - margin))
        if cfg.spin_mode == "auto" and m:
            qs = q[sol]
            ts = t[sol]
            if self._prev_sol is not None:
                q_prev = np.vstack([np.asarray(self._prev_sol[1])[None, :], qs[:-1]])
                t_prev = np.concatenate([[self._prev_sol[0]], ts[:-1]])
                near_prev = np.concatenate([[self._prev_sol[2]], near_gate[:-1]])
            else:
                q_prev = np.vstack([np.full((1, 4), np.nan), qs[:-1]])
                t_prev = np.concatenate([[np.nan], ts[:-1]])
                near_prev = np.concatenate([[True], near_gate[:-1]])
            gap = ts - t_prev
            dot = np.minimum(np.abs(qs[:, 0] * q_prev[:, 0] + qs[:, 1] * q_prev[:, 1]
                                    + qs[:, 2] * q_prev[:, 2] + qs[:, 3] * q_prev[:, 3]), 1.0)
            with np.errstate(invalid="ignore", divide="ignore"):
                rate = 2.0 * np.arccos(dot) / gap
            enter = rate > cfg.spin_rate_threshold_rps
            leave = rate < cfg.spin_exit_fraction * cfg.spin_rate_threshold_rps
            decided = ((gap > 0.0) & (gap <= cfg.spin_detect_max_gap_s) & ~near_gate & ~near_prev
                       & (enter | leave))
            pos = np.where(decided, np.arange(m), -1)
            last = np.maximum.accumulate(pos)
            state = np.where(last >= 0, enter[np.maximum(last, 0)], self._spin)
        else:
            state = np.full(m, self._spin)
        # spin flag of every kept row: the state after the latest solution at or before it
        k_pos = np.where(kept_sol, np.cumsum(kept_sol) - 1, -1)
        k_last = np.maximum.accumulate(k_pos) if k_pos.size else k_pos
        spin[kept_idx] = np.where(k_last >= 0, state[np.maximum(k_last, 0)] if m else False, self._spin)
        # -- AS rule: sequential over the solutions (a compiled loop, kit.as_rule)
        dt_sol = np.where(np.isfinite(dt_kept[kept_sol]), dt_kept[kept_sol], 0.0)
        ts_sol = np.ascontiguousarray(t[sol])
        qs_sol = np.ascontiguousarray(q[sol])
        fired = np.zeros(m, dtype=bool)
        prev = self._last_as
        last_fired = as_set_rule(ts_sol, qs_sol, dt_sol, np.ascontiguousarray(state, dtype=bool),
                           math.cos(0.5 * math.radians(cfg.as_threshold_deg)), cfg.spin_interval_s,
                           prev[0] if prev is not None else math.nan,
                           np.asarray(prev[1] if prev is not None else _NO_AS_SET, dtype=np.float64), fired)
        emit[sol[fired]] = True
        if last_fired >= 0:
            self._last_as = (float(ts_sol[last_fired]), tuple(qs_sol[last_fired].tolist()))
        if m:
            self._spin = bool(state[-1])
            self._prev_sol = (float(ts_sol[-1]), tuple(qs_sol[-1].tolist()), bool(near_gate[-1]))


def _stack(v: ArrayLike, n: int, name: str) -> FloatArray:
    arr = np.asarray(v, dtype=np.float64)
    if arr.ndim == 1 and n == 1 and arr.shape == (3,):
        arr = arr[np.newaxis]
    if arr.shape != (n, 3):
        raise CoreError(f"{name}: expected shape ({n}, 3), got {arr.shape}")
    return arr


def _flags(v: ArrayLike, n: int, name: str) -> BoolArray:
    arr = np.atleast_1d(np.asarray(v, dtype=bool))
    if arr.shape != (n,):
        raise CoreError(f"{name}: expected shape ({n},), got {arr.shape}")
    return arr
