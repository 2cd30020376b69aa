"""Field-line quantities of the PS-set product from IRBEM-LIB (the library SpacePy ships).

Everything here is computed by IRBEM-LIB, the library the radiation-belt community
uses for these quantities: its entry points are called directly (``ctypes``, on the
``libirbem`` that ``spacepy.irbempy`` loads), a whole chunk of points per call where
the entry point takes arrays, never through a hand-written tracer.  Internal field
IGRF (IRBEM's own coefficients, taken at mid-year as SpacePy's default
``IGRFset=0`` does), external field none (``kext = 0``, SpacePy's ``extMag='0'``:
the external models need OMNI data fetched at run time, and a quiet internal field
is what the Data Center's PS sets used too).

Per point (GEO position at its time), one field line serves every column:

- ``make_lstar1`` (all points in one call; what ``spacepy.irbempy.get_Lm`` calls,
  same options): McIlwain L (``Lm``; IRBEM returns a negative value where the field
  line is closed but reaches the atmosphere, the absolute value is the L value,
  SpacePy documentation), B at the point ``Blocal``, the magnetic local time ``MLT``
  (hours);
- ``find_magequator1``: the minimum B on the field line and its location (the
  magnetic equator of the line), as ``spacepy.irbempy.find_magequator``;
- two IRBEM traces of the line (``trace_field_line_towards_earth1``, IRBEM's RK4
  step along B, each toward increasing |B| until the geocentric distance drops
  below 1 Re):

  * the spacecraft's own half, from the spacecraft to its foot, with a step of at
    most 1/``OWN_STEPS`` of its height above the 100 km foot;
  * the other half, from the magnetic equator (started ``NUDGE`` steps beyond it,
    on the side away from the spacecraft, so the trace runs down the other half),
    with IRBEM's own coarse step of its foot-point and equator searches,
    r_eq / ``STEPS_PER_RE_EQ`` capped at ``DS_MAX_RE`` (``find_foot_point1``:
    Lb / 50, at most 1 Re).  Where that step is longer than ``DS_FINE_RE`` the
    line is traced again with ``DS_FINE_RE`` from the last point before the
    conjugate mirror point (or the foot), as ``find_foot_point1`` retraces its last
    step finer;

- on the traced points (equally spaced along the line within one trace), each
  crossing is bracketed by two consecutive points and found on the cubic through
  the four nearest, then corrected with the exact value at the interpolated
  point (Newton):

  * the 100 km foot points: geodetic altitude 100 km (``find_foot_point1`` with
    ``stop_alt = 100`` stops at the first RK point within 1 km below it); north
    (+1) is the foot reached along +B, south (-1) along -B, IRBEM's hemisphere
    flag; B there from ``get_field_multi``;
  * the conjugate mirror point (seed 000 section 3: "the conjugate point for
    particles mirroring at the spacecraft"): the point of the other half where
    |B| (``get_field_multi``) equals B at the spacecraft.  Fill where it lies below
    100 km (particles mirroring at the spacecraft reach the atmosphere in the
    other hemisphere), where B at the spacecraft is within ``EQUATOR_MARGIN`` of
    the equator's (the conjugate is the spacecraft's own neighbourhood) or where a
    trace fails.

Where the equator is unknown or the other half's trace does not run down the other
half, that foot comes from ``find_foot_point1`` from the spacecraft and the mirror
point is fill.  IRBEM reports failures (open field lines, traces that leave the
model) as its fill value -1e31; they become NaN here and the PS-set fill value on
export.  Positions come in as GEO (Earth-fixed, the caller rotates once:
:func:`sampex_att_ros.core.astro.ephemeris.gei_to_geo`).

Shapes: ``t_s`` (N,) s UTC since 1970, ``r_geo_m`` (N, 3) m.  Work is done in chunks
of ``chunk`` points, spread evenly over ``workers`` processes.
"""

from __future__ import annotations

import ctypes
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from ..core.arrays import BoolArray, FloatArray, IntArray
from ..core.astro.ephemeris import WGS84_A_M, WGS84_F, geo_from_geodetic, geodetic_from_geo
from ..core.astro.frames import as_vector_stack
from ..core.astro.timescale import as_time_stack, ydoy_from_utc

__all__ = [
    "FIELD_LINE_MODEL",
    "FieldLineColumns",
    "field_line_columns",
]

#: Field model of every column of this module (stated in the PS-set header).
FIELD_LINE_MODEL = ("IGRF (IRBEM-LIB via spacepy.irbempy, coefficients of mid-year), "
                    "no external field (extMag='0')")

#: Radius unit of IRBEM's GEO Cartesian input, km (IRBEM's ERA; spacepy.coordinates too).
IRBEM_RE_KM = 6371.2
#: IRBEM's fill value (variables.inc baddata); anything beyond 1e30 in magnitude is fill.
_IRBEM_FILL = 1e30
#: IRBEM's trace buffer (posit(3, 3000) of trace_field_line_towards_earth1).
_TRACE_MAX = 3000

#: Geodetic altitude of the North100km / South100km foot points, km.
_FOOT_ALT_KM = 100.0
#: Other half's trace step, r_eq / this (Re): IRBEM's own Lb / 50 of find_foot_point1,
#: find_magequator1 and make_lstar1 (Lb ~ r_eq, the dipole L).
STEPS_PER_RE_EQ = 50.0
#: Longest trace step, Re (find_foot_point1's cap against overshooting).
DS_MAX_RE = 1.0
#: Longest step between the traced points a crossing is interpolated on, Re (module doc).
DS_FINE_RE = 0.05
#: The spacecraft's own half: at least this many steps over its height above the foot.
OWN_STEPS = 4.0
#: Start of the other half's trace, in its steps beyond the equator (module doc): enough for
#: IRBEM's start test (|B| one step either way) to pick the far side, while the start, on the
#: equator's tangent, is off the line by (NUDGE ds)^2 / (2 R_curv) ~ 6e-6 r_eq (R_curv ~ r_eq / 3):
#: 0.05 km at r_eq = 1.2 Re, less at the feet (displacements map down by sqrt(B_eq / B)).
NUDGE = 0.1
#: No conjugate mirror point where B at the spacecraft is below this times the equator's.
EQUATOR_MARGIN = 1.001
#: Exact-value corrections (Newton) after the interpolated crossing.
_NEWTON = 2

#: Geocentric distance (Re) above which a point is surely above the 100 km foot altitude, and
#: below which surely under it (WGS-84 equatorial and polar radius + 100 km).
_R_ABOVE = (WGS84_A_M / 1000.0 + _FOOT_ALT_KM) / IRBEM_RE_KM
_R_BELOW = (WGS84_A_M * (1.0 - WGS84_F) / 1000.0 + _FOOT_ALT_KM) / IRBEM_RE_KM

#: IRBEM options: only options(2) = 0 (IGRF coefficients of mid-year, SpacePy's IGRFset=0)
#: and options(5) = 0 (internal field IGRF) act on the routines called here; options(1) = 0:
#: no L* (what get_Lm asks of make_lstar1).
_OPTIONS = np.zeros(5, dtype=np.int32)
_KEXT = np.zeros(1, dtype=np.int32)  # no external field
_SYSAXES_GEO = np.ones(1, dtype=np.int32)  # GEO Cartesian, Re

_IRBEM_CALLS = ("make_lstar1", "find_magequator1", "traces", "crossings", "find_foot_point1")


@dataclass(frozen=True)
class FieldLineColumns:
    """IRBEM results per point, each (N,), NaN where IRBEM gave no value.

    ``l_shell`` |Lm| (dimensionless), ``b_local_nT``, ``mlt_h`` (hours),
    ``eq_b_nT``, ``eq_alt_km``, ``eq_lon_deg`` (east, 0-360), ``eq_lat_deg`` (geodetic),
    ``north_*`` / ``south_*`` the same at the 100 km foot points; ``mirror_*`` the
    conjugate mirror point; ``seconds`` wall time per part (module doc order) summed over the
    chunks, ``cpu_workers`` the CPU seconds of all chunks and ``cpu_busiest_process`` those of
    the process that worked longest (the wall time the parts take on free cores).
    """

    l_shell: FloatArray
    b_local_nT: FloatArray
    mlt_h: FloatArray
    eq_b_nT: FloatArray
    eq_alt_km: FloatArray
    eq_lon_deg: FloatArray
    eq_lat_deg: FloatArray
    north_b_nT: FloatArray
    north_alt_km: FloatArray
    north_lon_deg: FloatArray
    north_lat_deg: FloatArray
    south_b_nT: FloatArray
    south_alt_km: FloatArray
    south_lon_deg: FloatArray
    south_lat_deg: FloatArray
    mirror_alt_km: FloatArray
    mirror_lon_deg: FloatArray
    mirror_lat_deg: FloatArray
    seconds: dict[str, float] = field(default_factory=dict)


# ---------------------------------------------------------------- IRBEM entry points


@dataclass(frozen=True)
class _Irbem:
    """IRBEM-LIB entry points (Fortran, every argument by reference: addresses)."""

    make_lstar1: Callable[..., None]
    find_magequator1: Callable[..., None]
    trace_towards_earth1: Callable[..., None]
    get_field_multi: Callable[..., None]
    find_foot_point1: Callable[..., None]


@lru_cache(maxsize=1)
def _irbem() -> _Irbem:
    """The entry points of the libirbem spacepy.irbempy loaded (own ctypes handles: SpacePy's
    function objects keep their own argument types)."""
    import spacepy.irbempy as ib

    lib = ctypes.CDLL(ib.irbemlib._name)

    def entry(name: str, n_args: int) -> Callable[..., None]:
        fn = getattr(lib, f"{name}_")
        fn.argtypes = [ctypes.c_void_p] * n_args
        fn.restype = None
        return fn  # type: ignore[no-any-return]

    return _Irbem(
        make_lstar1=entry("make_lstar1", 17),
        find_magequator1=entry("find_magequator1", 12),
        trace_towards_earth1=entry("trace_field_line_towards_earth1", 13),
        get_field_multi=entry("get_field_multi", 13),
        find_foot_point1=entry("find_foot_point1", 15),
    )


def _addr(a: np.ndarray) -> int:
    """Address of ``a``'s data (IRBEM takes every argument by reference); the caller keeps ``a``
    referenced until the call returns."""
    return int(a.ctypes.data)


@dataclass(frozen=True)
class _Times:
    """IRBEM's time inputs per point: year, day of year (int32), UT s of day (float64)."""

    year: np.ndarray
    doy: np.ndarray
    ut_s: np.ndarray

    @classmethod
    def of(cls, t_s: FloatArray) -> _Times:
        year, doy, sod = ydoy_from_utc(t_s)
        return cls(year.astype(np.int32), doy.astype(np.int32), np.ascontiguousarray(sod, dtype=np.float64))

    def take(self, rec: IntArray) -> _Times:
        return _Times(self.year[rec], self.doy[rec], self.ut_s[rec])


def _fill_nan(a: FloatArray) -> FloatArray:
    out: FloatArray = np.where(np.abs(a) < _IRBEM_FILL, a, np.nan)
    return out


def _columns_of(x_re: FloatArray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x = np.ascontiguousarray(x_re, dtype=np.float64)
    return np.ascontiguousarray(x[:, 0]), np.ascontiguousarray(x[:, 1]), np.ascontiguousarray(x[:, 2])


def _make_lstar(tm: _Times, geo_re: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(Lm, Blocal nT, MLT h), each (K,), of make_lstar1 on all K points in one call."""
    k = geo_re.shape[0]
    x1, x2, x3 = _columns_of(geo_re)
    magin = np.zeros((k, 25))  # maginput(25, ntime), unused without an external field
    lm, lstar, blocal, bmin, xj, mlt = (np.empty(k) for _ in range(6))
    ntime = np.array([k], dtype=np.int32)  # every array stays referenced while IRBEM reads it
    _irbem().make_lstar1(
        _addr(ntime), _addr(_KEXT), _addr(_OPTIONS), _addr(_SYSAXES_GEO),
        _addr(tm.year), _addr(tm.doy), _addr(tm.ut_s), _addr(x1), _addr(x2), _addr(x3), _addr(magin),
        _addr(lm), _addr(lstar), _addr(blocal), _addr(bmin), _addr(xj), _addr(mlt),
    )
    return _fill_nan(lm), _fill_nan(blocal), _fill_nan(mlt)


def _magequator(tm: _Times, geo_re: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(Bmin nT (K,), its location GEO Re (K, 3)) of find_magequator1 per point; NaN = fill."""
    k = geo_re.shape[0]
    fn = _irbem().find_magequator1
    x = np.ascontiguousarray(geo_re, dtype=np.float64)
    magin = np.zeros(25)
    bmin = np.empty(k)
    eq = np.empty((k, 3))
    a_x, a_y, a_d, a_u = _addr(x), _addr(tm.year), _addr(tm.doy), _addr(tm.ut_s)
    a_b, a_e = _addr(bmin), _addr(eq)
    fixed = (_addr(_KEXT), _addr(_OPTIONS), _addr(_SYSAXES_GEO))
    a_m = _addr(magin)
    for i in range(k):
        fn(*fixed, a_y + 4 * i, a_d + 4 * i, a_u + 8 * i, a_x + 24 * i, a_x + 24 * i + 8, a_x + 24 * i + 16,
           a_m, a_b + 8 * i, a_e + 24 * i)
    bad = ~(np.abs(bmin) < _IRBEM_FILL) | ~np.all(np.abs(eq) < _IRBEM_FILL, axis=1)
    bmin[bad] = np.nan
    eq[bad] = np.nan
    return bmin, eq


def _field(tm: _Times, x_re: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(|B| nT (K,), B GEO nT (K, 3)) of get_field_multi at GEO points (K, 3) Re at ``tm`` (K);
    NaN where a point is not finite or IRBEM fails."""
    k = x_re.shape[0]
    b = np.full(k, np.nan)
    bv = np.full((k, 3), np.nan)
    ok = np.flatnonzero(np.all(np.isfinite(x_re), axis=1))
    if ok.size:
        t = tm.take(ok)
        x1, x2, x3 = _columns_of(x_re[ok])
        magin = np.zeros((ok.size, 25))
        bl = np.empty(ok.size)
        bx = np.empty((ok.size, 3))
        ntime = np.array([ok.size], dtype=np.int32)  # referenced while IRBEM reads it
        _irbem().get_field_multi(
            _addr(ntime), _addr(_KEXT), _addr(_OPTIONS), _addr(_SYSAXES_GEO),
            _addr(t.year), _addr(t.doy), _addr(t.ut_s), _addr(x1), _addr(x2), _addr(x3), _addr(magin),
            _addr(bx), _addr(bl),
        )
        good = np.abs(bl) < _IRBEM_FILL
        b[ok[good]] = bl[good]
        bv[ok[good]] = bx[good]
    return b, bv


def _foot_points(tm: _Times, geo_re: FloatArray, hemi: np.ndarray) -> FloatArray:
    """GEO Re (K, 3) of find_foot_point1 at 100 km from each point, hemisphere ``hemi`` (+1 N, -1 S);
    NaN where it fails (the fallback of the module doc)."""
    k = geo_re.shape[0]
    fn = _irbem().find_foot_point1
    x = np.ascontiguousarray(geo_re, dtype=np.float64)
    h = np.ascontiguousarray(hemi, dtype=np.int32)
    stop = np.array([_FOOT_ALT_KM])
    magin = np.zeros(25)
    gdz = np.empty((k, 3))
    bf = np.empty(3)
    bm = np.empty(1)
    a_x, a_y, a_d, a_u = _addr(x), _addr(tm.year), _addr(tm.doy), _addr(tm.ut_s)
    a_h, a_g = _addr(h), _addr(gdz)
    fixed = (_addr(_KEXT), _addr(_OPTIONS), _addr(_SYSAXES_GEO))
    for i in range(k):
        fn(*fixed, a_y + 4 * i, a_d + 4 * i, a_u + 8 * i, a_x + 24 * i, a_x + 24 * i + 8, a_x + 24 * i + 16,
           _addr(stop), a_h + 4 * i, _addr(magin), a_g + 24 * i, _addr(bf), _addr(bm))
    out: FloatArray = np.full((k, 3), np.nan)
    ok = np.all(np.abs(gdz) < _IRBEM_FILL, axis=1)
    if np.any(ok):
        out[ok] = _geo_re_of_gdz(gdz[ok])
    return out


def _geo_re_of_gdz(gdz: FloatArray) -> FloatArray:
    """GEO Cartesian (K, 3) Re of IRBEM GDZ points (alt km, lat deg, lon deg) (K, 3)."""
    out: FloatArray = geo_from_geodetic(np.radians(gdz[:, 1]), np.radians(gdz[:, 2]), gdz[:, 0] * 1000.0) / (
        IRBEM_RE_KM * 1000.0)
    return out


# ---------------------------------------------------------------- traced lines


@dataclass(frozen=True)
class _Line:
    """Traced points of K lines, concatenated record by record in order of arc length.

    ``rec`` (M,) record index, ``s_re`` (M,) arc length along the line (Re), ``x_re`` (M, 3)
    GEO Re; record k's points are ``first[k] : first[k] + count[k]`` (count 0: no trace).
    """

    rec: IntArray
    s_re: FloatArray
    x_re: FloatArray
    first: IntArray
    count: IntArray

    @classmethod
    def of(cls, rec: IntArray, s_re: FloatArray, x_re: FloatArray, k: int) -> _Line:
        """The line of points already in record, then arc-length order."""
        first = np.searchsorted(rec, np.arange(k)).astype(np.int64)
        count = np.searchsorted(rec, np.arange(k), side="right").astype(np.int64) - first
        return cls(rec, s_re, x_re, first, count)

    def merged(self, keep: BoolArray, other: _Line) -> _Line:
        """This line's points where ``keep`` (M,) and all of ``other`` (same K), in order."""
        rec = np.concatenate([self.rec[keep], other.rec])
        s = np.concatenate([self.s_re[keep], other.s_re])
        lo, hi = (float(np.min(s)), float(np.max(s))) if s.size else (0.0, 0.0)
        order = np.argsort(rec + 0.5 * (s - lo) / (hi - lo + 1.0), kind="stable")
        return _Line.of(rec[order], s[order], np.concatenate([self.x_re[keep], other.x_re])[order],
                        self.first.size)


def _trace(tm: _Times, x0_re: FloatArray, ds_re: FloatArray, s0_re: FloatArray) -> _Line:
    """IRBEM trace_field_line_towards_earth1 from each finite start (K, 3) GEO Re with step
    ``ds_re`` (K,) Re, toward increasing |B| to 1 Re; arc length from ``s0_re`` (K,)."""
    k = x0_re.shape[0]
    fn = _irbem().trace_towards_earth1
    x = np.ascontiguousarray(x0_re, dtype=np.float64)
    ds = np.array(ds_re, dtype=np.float64)  # a copy: IRBEM turns the step's sign toward increasing |B|
    step = np.abs(ds)
    magin = np.zeros(25)
    ind = np.zeros(1, dtype=np.int32)
    count = np.zeros(k, dtype=np.int64)
    todo = np.flatnonzero(np.all(np.isfinite(x), axis=1) & np.isfinite(ds) & (ds > 0.0))
    buf = np.empty((_TRACE_MAX + 64 * todo.size, 3))  # every call writes _TRACE_MAX rows
    off = 0
    a_x, a_y, a_d, a_u, a_s = _addr(x), _addr(tm.year), _addr(tm.doy), _addr(tm.ut_s), _addr(ds)
    fixed = (_addr(_KEXT), _addr(_OPTIONS), _addr(_SYSAXES_GEO))
    a_m, a_i, a_b = _addr(magin), _addr(ind), _addr(buf)
    for i in todo.tolist():
        if off + _TRACE_MAX > buf.shape[0]:
            buf = np.concatenate([buf[:off], np.empty((max(buf.shape[0], _TRACE_MAX), 3))])
            a_b = _addr(buf)
        ind[0] = 0
        fn(*fixed, a_y + 4 * i, a_d + 4 * i, a_u + 8 * i, a_x + 24 * i, a_x + 24 * i + 8, a_x + 24 * i + 16,
           a_m, a_s + 8 * i, a_b + 24 * off, a_i)
        n = int(ind[0])
        if n >= 2:
            count[i] = n
            off += n
    rec = np.repeat(np.arange(k), count)
    j = np.arange(off) - np.repeat(np.cumsum(count) - count, count)
    return _Line.of(rec, s0_re[rec] + j * step[rec], buf[:off].copy(), k)


def _first_below(line: _Line) -> IntArray:
    """Index (K,) into ``line`` of each record's first point at or below the 100 km geodetic
    altitude (-1: none, or no point above it before)."""
    r = np.linalg.norm(line.x_re, axis=1)
    below = r < _R_BELOW
    band = np.flatnonzero((r >= _R_BELOW) & (r < _R_ABOVE))
    if band.size:
        below[band] = _alt_km(line.x_re[band]) <= _FOOT_ALT_KM
    return _first_true(line, below)


def _first_true(line: _Line, flag: BoolArray) -> IntArray:
    """Index (K,) of each record's first point where ``flag`` (M,) (-1: none, or at its first point)."""
    k = line.first.size
    out = np.full(k, -1, dtype=np.int64)
    hit = np.flatnonzero(flag)
    if hit.size:
        recs, where = np.unique(line.rec[hit], return_index=True)
        out[recs] = hit[where]
    out[out == line.first] = -1
    return out


def _alt_km(x_re: FloatArray) -> FloatArray:
    alt: FloatArray = geodetic_from_geo(x_re * IRBEM_RE_KM * 1000.0)[2] / 1000.0
    return alt


def _lagrange(s_nodes: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Weights (K, 4) of the cubic through abscissae ``s_nodes`` (K, 4) at ``s`` (K,), and of its
    derivative."""
    w = np.ones_like(s_nodes)
    dw = np.zeros_like(s_nodes)
    for j in range(4):
        others = [m for m in range(4) if m != j]
        den = np.prod([s_nodes[:, j] - s_nodes[:, m] for m in others], axis=0)
        fac = [s - s_nodes[:, m] for m in others]
        w[:, j] = fac[0] * fac[1] * fac[2] / den
        dw[:, j] = (fac[1] * fac[2] + fac[0] * fac[2] + fac[0] * fac[1]) / den
    return w, dw


def _crossing(
    line: _Line, j: IntArray, value: Callable[[IntArray, FloatArray], FloatArray], target: FloatArray
) -> FloatArray:
    """GEO Re (K, 3) where ``value`` (increasing along the line) equals ``target`` (K,), between the
    points ``j - 1`` and ``j`` (K,) of ``line`` (-1: none -> NaN).

    ``value(rec, x_re)`` gives the exact value at points (P, 3) of records ``rec`` (P,).  The
    crossing is solved on the cubic through the four points nearest the bracket (within
    the record), then corrected ``_NEWTON`` times with the exact value (module doc).
    """
    k = j.size
    out: FloatArray = np.full((k, 3), np.nan)
    ok = np.flatnonzero((j >= 0) & (line.count >= 4))
    if ok.size == 0:
        return out
    jj = j[ok]
    lo = line.first[ok]
    hi = lo + line.count[ok] - 4
    st0 = np.clip(jj - 2, lo, hi)
    st = st0[:, None] + np.arange(4)
    s_n, x_n = line.s_re[st], line.x_re[st]
    v_n = value(np.repeat(ok, 4), x_n.reshape(-1, 3)).reshape(-1, 4)
    tgt = target[ok]
    rows = np.arange(ok.size)
    s_a, s_b = line.s_re[jj - 1], line.s_re[jj]
    v_a, v_b = v_n[rows, jj - 1 - st0], v_n[rows, jj - st0]
    with np.errstate(invalid="ignore", divide="ignore"):
        s = s_a + (tgt - v_a) / (v_b - v_a) * (s_b - s_a)
        for _ in range(3):  # Newton on the cubic
            w, dw = _lagrange(s_n, s)
            s = np.clip(s - (np.sum(w * v_n, axis=1) - tgt) / np.sum(dw * v_n, axis=1), s_a, s_b)
        x = np.einsum("kj,kjc->kc", _lagrange(s_n, s)[0], x_n)
        for _ in range(_NEWTON):  # Newton with the exact value, the cubic's slope
            w, dw = _lagrange(s_n, s)
            s = np.clip(s - (value(ok, x) - tgt) / np.sum(dw * v_n, axis=1), s_a, s_b)
            x = np.einsum("kj,kjc->kc", _lagrange(s_n, s)[0], x_n)
    good = np.all(np.isfinite(x), axis=1)
    out[ok[good]] = x[good]
    return out


def _bisect_first(line: _Line, lo: IntArray, hi: IntArray, past: Callable[[IntArray, IntArray], BoolArray]
                  ) -> IntArray:
    """First point index in (lo, hi] (K,) where ``past(rec, index)`` holds, given it fails at ``lo``
    and holds at ``hi`` and is monotone between (bisection; -1 where lo < 0)."""
    lo, hi = lo.copy(), hi.copy()
    act = np.flatnonzero((lo >= 0) & (hi > lo + 1))
    while act.size:
        mid = (lo[act] + hi[act]) // 2
        p = past(act, mid)
        hi[act[p]] = mid[p]
        lo[act[~p]] = mid[~p]
        act = act[hi[act] > lo[act] + 1]
    return np.where(lo >= 0, hi, -1)


# ---------------------------------------------------------------- one chunk


def _gdz(x_re: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(alt_km, lon_deg 0-360, lat_deg) WGS-84 of GEO Cartesian points in Re (NaN kept)."""
    out = np.full((x_re.shape[0], 3), np.nan)
    ok = np.all(np.isfinite(x_re), axis=1)
    if np.any(ok):
        lat, lon, alt = geodetic_from_geo(x_re[ok] * IRBEM_RE_KM * 1000.0)
        out[ok, 0] = alt / 1000.0
        out[ok, 1] = np.mod(np.degrees(lon), 360.0)
        out[ok, 2] = np.degrees(lat)
    return out[:, 0], out[:, 1], out[:, 2]


def _direction(line: _Line, b_dir: FloatArray) -> FloatArray:
    """+1 where a record's trace starts along ``b_dir`` (K, 3) (the field there), -1 against it,
    NaN where it was not traced."""
    out = np.full(line.first.size, np.nan)
    has = np.flatnonzero(line.count >= 2)
    f = line.first[has]
    out[has] = np.sign(np.einsum("ij,ij->i", line.x_re[f + 1] - line.x_re[f], b_dir[has]))
    return out


@dataclass(frozen=True)
class _Field:
    """Point-wise IRBEM values of one chunk's records (``rec`` (P,) index, ``x_re`` (P, 3) GEO Re)."""

    tm: _Times

    def b(self, rec: IntArray, x_re: FloatArray) -> FloatArray:
        """|B| nT (P,)."""
        return _field(self.tm.take(rec), x_re)[0]

    def log_b(self, rec: IntArray, x_re: FloatArray) -> FloatArray:
        with np.errstate(divide="ignore", invalid="ignore"):
            out: FloatArray = np.log(self.b(rec, x_re))
        return out

    @staticmethod
    def minus_alt(rec: IntArray, x_re: FloatArray) -> FloatArray:
        """Minus the geodetic altitude, km (increasing toward the foot)."""
        out: FloatArray = -_alt_km(x_re)
        return out


def _other_half(
    fld: _Field, eq: FloatArray, bhat_eq: FloatArray, ds: FloatArray, s_own: FloatArray, b_sc: FloatArray,
    b_eq: FloatArray,
) -> tuple[_Line, IntArray, IntArray, BoolArray]:
    """The other half of each line (module doc): its points from the magnetic equator ``eq``
    (K, 3) on, the index (K,) of the first at or below 100 km and of the first with |B| at
    least ``b_sc`` (-1: none / no mirror point above that foot), and where it was traced."""
    k = eq.shape[0]
    tm = fld.tm
    start = eq - (s_own * NUDGE * ds)[:, None] * bhat_eq
    line = _trace(tm, start, ds, np.zeros(k))
    ok = _direction(line, bhat_eq) == -s_own
    # the equator is the line's first point, NUDGE steps before the trace's start
    with_eq = np.flatnonzero(ok)
    line = line.merged(np.isin(line.rec, with_eq), _Line.of(with_eq, -NUDGE * ds[with_eq], eq[with_eq], k))
    j_foot = _first_below(line)
    b_node = np.full(k, np.nan)
    got = np.flatnonzero(j_foot >= 0)
    b_node[got] = fld.b(got, line.x_re[j_foot[got]])
    with np.errstate(invalid="ignore"):
        mirror = ok & (b_sc > EQUATOR_MARGIN * b_eq) & (b_sc < b_node)

    def past(rec: IntArray, idx: IntArray) -> BoolArray:
        with np.errstate(invalid="ignore"):
            out: BoolArray = fld.b(rec, line.x_re[idx]) >= b_sc[rec]
        return out

    def bracket() -> IntArray:
        return _bisect_first(line, np.where(mirror, line.first, -1), np.where(mirror, j_foot, -1), past)

    j_mir = bracket()
    # where the step is coarse, the line again finer from its last point before the mirror point
    # (or the foot; never from the equator, where the direction is undecided)
    coarse = np.flatnonzero((ds > DS_FINE_RE) & (j_foot >= 0))
    if coarse.size:
        before = np.where(j_mir[coarse] >= 0, j_mir[coarse], j_foot[coarse]) - 1
        r0 = np.maximum(before, line.first[coarse] + 1)
        x0 = np.full((k, 3), np.nan)
        cut = np.full(k, np.inf)
        x0[coarse], cut[coarse] = line.x_re[r0], line.s_re[r0]
        fine = _trace(tm, x0, np.full(k, DS_FINE_RE), np.where(np.isfinite(cut), cut, 0.0))
        redo = fine.count >= 2
        line = line.merged(~(redo[line.rec] & (line.s_re >= cut[line.rec])), fine)
        j_foot = _first_below(line)
        j_mir = bracket()
    return line, j_foot, j_mir, ok


def _chunk_columns(t: FloatArray, geo_m: FloatArray) -> tuple[dict[str, FloatArray], dict[str, float]]:
    """IRBEM results (column name -> (K,)) and wall times of one chunk of finite points (and
    ``cpu``, its CPU seconds, ``pid``, the process that ran it)."""
    cpu0 = time.process_time()
    c0 = time.perf_counter()
    n = t.shape[0]
    both = np.concatenate([np.arange(n), np.arange(n)])
    tm = _Times.of(t)
    fld = _Field(tm)
    sc = geo_m / (IRBEM_RE_KM * 1000.0)
    lm, b_sc, mlt = _make_lstar(tm, sc)
    c1 = time.perf_counter()
    b_eq, eq = _magequator(tm, sc)
    c2 = time.perf_counter()

    bv = _field(tm.take(both), np.concatenate([sc, eq]))[1]
    bv_sc, bhat_eq = bv[:n], bv[n:] / np.linalg.norm(bv[n:], axis=1, keepdims=True)
    r_eq = np.linalg.norm(eq, axis=1)
    r_line = np.where(np.isfinite(r_eq), r_eq, np.linalg.norm(sc, axis=1))
    ds = np.minimum(r_line / STEPS_PER_RE_EQ, DS_MAX_RE)
    h_sc_re = (_alt_km(sc) - _FOOT_ALT_KM) / IRBEM_RE_KM
    own = _trace(tm, sc, np.minimum(ds, h_sc_re / OWN_STEPS), np.zeros(n))
    s_own = _direction(own, bv_sc)  # +1: the own foot is IRBEM's north (along B)
    oth, j_foot, j_mir, oth_ok = _other_half(fld, eq, bhat_eq, ds, s_own, b_sc, b_eq)
    c3 = time.perf_counter()

    foot_own = _crossing(own, _first_below(own), fld.minus_alt, np.full(n, -_FOOT_ALT_KM))
    foot_oth = _crossing(oth, j_foot, fld.minus_alt, np.full(n, -_FOOT_ALT_KM))
    c4 = time.perf_counter()
    # fallback (module doc): find_foot_point1 from the spacecraft
    back = np.flatnonzero(~oth_ok & np.isfinite(s_own))
    if back.size:
        foot_oth[back] = _foot_points(tm.take(back), sc[back], (-s_own[back]).astype(np.int32))
    lost = np.flatnonzero(~np.isfinite(s_own))
    if lost.size:
        s_own[lost] = 1.0
        foot_own[lost] = _foot_points(tm.take(lost), sc[lost], np.ones(lost.size, dtype=np.int32))
        foot_oth[lost] = _foot_points(tm.take(lost), sc[lost], -np.ones(lost.size, dtype=np.int32))
    c5 = time.perf_counter()
    b_feet = fld.b(both, np.concatenate([foot_own, foot_oth]))
    b_own, b_oth = b_feet[:n], b_feet[n:]
    with np.errstate(invalid="ignore", divide="ignore"):
        above = oth_ok & (b_sc < b_oth)  # the mirror point above the other 100 km foot
        mirror = _crossing(oth, np.where(above, j_mir, -1), fld.log_b, np.log(b_sc))

    north = s_own > 0
    cols: dict[str, FloatArray] = {"l_shell": np.abs(lm), "b_local_nT": b_sc, "mlt_h": mlt, "eq_b_nT": b_eq}
    cols["eq_alt_km"], cols["eq_lon_deg"], cols["eq_lat_deg"] = _gdz(eq)
    for pre, mine in (("north", north), ("south", ~north)):
        cols[f"{pre}_b_nT"] = np.where(mine, b_own, b_oth)
        cols[f"{pre}_alt_km"], cols[f"{pre}_lon_deg"], cols[f"{pre}_lat_deg"] = _gdz(
            np.where(mine[:, None], foot_own, foot_oth))
    cols["mirror_alt_km"], cols["mirror_lon_deg"], cols["mirror_lat_deg"] = _gdz(mirror)
    c6 = time.perf_counter()
    secs = {"make_lstar1": c1 - c0, "find_magequator1": c2 - c1, "traces": c3 - c2,
            "crossings": (c4 - c3) + (c6 - c5), "find_foot_point1": c5 - c4,
            "cpu": time.process_time() - cpu0, "pid": float(os.getpid())}
    return cols, secs


def field_line_columns(
    t_s: ArrayLike, r_geo_m: ArrayLike, *, chunk: int = 2000, workers: int = 1
) -> FieldLineColumns:
    """IRBEM field-line quantities (module doc) at ``r_geo_m`` (N, 3) m GEO, times ``t_s`` (N,).

    Rows with a non-finite position are NaN without calling IRBEM.  ``workers`` > 1
    spreads the chunks over that many processes (``concurrent.futures``), the same number
    of points to each; the results do not depend on it.  ``seconds`` sums the per-part
    wall times over chunks (so with workers > 1 it exceeds the wall time).
    """
    t = as_time_stack(t_s)
    r = as_vector_stack(r_geo_m, name="r_geo_m")
    if r.shape[0] != t.shape[0]:
        raise ValueError(f"r_geo_m: {r.shape[0]} positions but {t.shape[0]} times in t_s")
    if chunk < 1:
        raise ValueError(f"chunk: expected >= 1, got {chunk}")
    if workers < 1:
        raise ValueError(f"workers: expected >= 1, got {workers}")
    n = t.shape[0]
    names = [f.name for f in FieldLineColumns.__dataclass_fields__.values() if f.name != "seconds"]
    cols = {k: np.full(n, np.nan) for k in names}
    secs = dict.fromkeys(_IRBEM_CALLS, 0.0)
    good = np.flatnonzero(np.all(np.isfinite(r), axis=1))
    # equal parts of at most ``chunk`` points, a multiple of ``workers`` of them so every
    # process gets the same share (the wall time is the busiest worker's)
    n_parts = -(-good.size // chunk)
    if workers > 1:
        n_parts = workers * -(-max(n_parts, workers) // workers)
    parts = [p for p in np.array_split(good, max(n_parts, 1)) if p.size]
    if workers == 1 or len(parts) < 2:
        results = [_chunk_columns(t[idx], r[idx]) for idx in parts]
    else:
        from concurrent.futures import ProcessPoolExecutor

        import spacepy.irbempy  # noqa: F401  - once here, before the workers: its first import
        # writes SpacePy's configuration file, which concurrent first imports would race on

        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(_chunk_columns, [t[idx] for idx in parts], [r[idx] for idx in parts],
                                    chunksize=max(1, len(parts) // workers)))
    cpu_by_process: dict[float, float] = {}
    for idx, (part_cols, part_secs) in zip(parts, results, strict=True):
        for k, v in part_cols.items():
            cols[k][idx] = v
        for name in _IRBEM_CALLS:
            secs[name] += part_secs[name]
        pid = part_secs["pid"]
        cpu_by_process[pid] = cpu_by_process.get(pid, 0.0) + part_secs["cpu"]
    secs["cpu_workers"] = sum(cpu_by_process.values())
    secs["cpu_busiest_process"] = max(cpu_by_process.values(), default=0.0)
    return FieldLineColumns(**cols, seconds=secs)
