"""Field-line quantities of the PS-set product from SpacePy's IRBEM interface.

Everything here is computed by ``spacepy.irbempy`` (IRBEM-LIB), the library the
radiation-belt community uses for these quantities, never by a hand-written
trace: internal field IGRF of date (IRBEM's own coefficients), external field
none (``extMag='0'``: the external models need OMNI data fetched at run time,
and a quiet internal field is what the Data Center's PS sets used too).

Per point (GEO position at its time):

- ``get_Lm`` with a local pitch angle of 90 deg: McIlwain L (``Lm``; IRBEM
  returns a negative value where the field line is closed but reaches the
  atmosphere, the absolute value is the L value, SpacePy documentation), B at the
  point ``Blocal``, the minimum B on the field line ``Bmin`` and the magnetic local
  time ``MLT`` (hours);
- ``find_magequator``: the location of that minimum (the magnetic equator of the
  field line);
- IRBEM's foot-point trace (``find_foot_point1``, the routine behind
  ``spacepy.irbempy.find_footpoint``, called per point through
  ``spacepy.irbempy.irbemlib``) with ``alt=100`` and hemisphere north (+1) / south
  (-1): B and geodetic location where the field line crosses 100 km altitude.  The
  trace costs in proportion to its length, and any point of the line is as good a
  start as another, so the foot in the spacecraft's own half of the line (the side
  of its magnetic equator the spacecraft is on) is traced from the spacecraft and
  the other from the line's magnetic-equator point (half a line instead of a whole
  one); both from the spacecraft where the equator is unknown.  A test checks them
  against ``find_footpoint`` called from the spacecraft.

- the conjugate mirror point (seed 000 section 3: "the conjugate point for
  particles mirroring at the spacecraft"): the point of the other half of the
  field line (beyond its magnetic equator) where |B| equals B at the spacecraft.
  The foot-point trace stops at a given altitude below its start, so the altitude
  is solved for, in ``MIRROR_STEPS`` traces (the closest kept):

  1. first guess: the spacecraft's place on its own half of the line, carried to
     the other half.  With x = log(r / r_eq) / log(r_foot / r_eq) and
     y = log(B / B_eq) / log(B_foot / B_eq) on each half (0 at the equator, 1 at the
     100 km foot), y = x^p through the spacecraft's (x, y) gives p; the other half's
     y of B = B_sc then gives its x, hence r.  (A dipole's halves are mirror images,
     so there the guess is exact.)  Where that is undefined (the spacecraft at its
     equator), B ~ r^-3 from the other foot.  The guess is raised by
     ``MIRROR_MARGIN_KM`` so the first trace usually stops above the point;
  2. each next altitude by a secant in log B vs log r through the last two
     points of the line (the first pair: the 100 km foot and the first trace);
  3. a trace that stopped above the point (|B| still below B_sc) is the start of
     the next, which then covers the few kilometres left instead of half the line;
     one that went below restarts from the last start above it.

  Kept when the |B| found is within ``MIRROR_TOL`` of B at the spacecraft; fill
  where the conjugate lies below 100 km (particles mirroring at the spacecraft
  reach the atmosphere in the other hemisphere), where B at the spacecraft is
  within 0.1 % of the equator's (the conjugate is the spacecraft's own
  neighbourhood) or where the trace fails.

IRBEM reports failures (open field lines, traces that leave the model) as its fill
value, which SpacePy turns into NaN; they stay NaN here and become the PS-set fill
value on export.  Positions come in as GEI (TEME of date, the project's GEI) and are
rotated to GEO with :func:`sampex_att_ros.core.astro.ephemeris.gei_to_geo`.

Shapes: ``t_s`` (N,) s UTC since 1970, ``r_gei_m`` (N, 3) m.  Work is done in
chunks of ``chunk`` points (IRBEM's arrays are sized per call).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..core.arrays import FloatArray
from ..core.astro.ephemeris import gei_to_geo, geo_from_geodetic, geodetic_from_geo
from ..core.astro.frames import as_vector_stack
from ..core.astro.timescale import as_time_stack

__all__ = [
    "FIELD_LINE_MODEL",
    "FieldLineColumns",
    "field_line_columns",
    "irbem_inputs",
]

#: Field model of every column of this module (stated in the PS-set header).
FIELD_LINE_MODEL = "IGRF of date (IRBEM-LIB via spacepy.irbempy), no external field (extMag='0')"

#: Radius unit of IRBEM's GEO Cartesian input, km (spacepy.coordinates uses Re = 6371.2 km).
IRBEM_RE_KM = 6371.2

_FOOT_ALT_KM = 100.0
#: Largest relative |B| mismatch accepted at the conjugate mirror point.
MIRROR_TOL = 0.005
#: Traces per point for the conjugate mirror point (first guess + secant steps).
MIRROR_STEPS = 3
#: Height added to the first guess of the conjugate mirror altitude, km (module doc).
MIRROR_MARGIN_KM = 100.0


@dataclass(frozen=True)
class FieldLineColumns:
    """IRBEM results per point, each (N,), NaN where IRBEM gave no value.

    ``l_shell`` |Lm| (dimensionless), ``b_local_nT``, ``mlt_h`` (hours),
    ``eq_b_nT``, ``eq_alt_km``, ``eq_lon_deg`` (east, 0-360), ``eq_lat_deg`` (geodetic),
    ``north_*`` / ``south_*`` the same at the 100 km foot points; ``mirror_*`` the
    conjugate mirror point; ``seconds`` wall time per IRBEM call name.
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


def irbem_inputs(t_s: ArrayLike, r_gei_m: ArrayLike) -> tuple[object, object]:
    """(spacepy Ticktock, spacepy Coords GEO car in Re) of GEI positions (N, 3) m at ``t_s``."""
    import spacepy.time as spt

    t = as_time_stack(t_s)
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    geo_re = gei_to_geo(r, t) / (IRBEM_RE_KM * 1000.0)
    ticks = spt.Ticktock(_iso(t), "ISO")
    return ticks, _geo_loci(ticks, geo_re)


def _geo_loci(ticks: object, geo_re: FloatArray) -> object:
    """spacepy Coords of GEO Cartesian points (K, 3) Re at ``ticks`` (IRBEM's input)."""
    import spacepy.coordinates as spc

    return spc.Coords(geo_re, "GEO", "car", ticks=ticks)


def _geo_re_of_gdz(gdz: FloatArray) -> FloatArray:
    """GEO Cartesian (K, 3) Re of IRBEM GDZ points (alt km, lat deg, lon deg) (K, 3)."""
    return geo_from_geodetic(np.radians(gdz[:, 1]), np.radians(gdz[:, 2]), gdz[:, 0] * 1000.0) / (
        IRBEM_RE_KM * 1000.0)


def _iso(t: FloatArray) -> list[str]:
    ms = np.round(t * 1000.0).astype("int64").astype("datetime64[ms]")
    return [str(x) for x in ms]


def _nan_fill(x: object) -> FloatArray:
    a = np.asarray(x, dtype=np.float64).reshape(-1)
    return np.where(np.abs(a) > 1e30, np.nan, a)


def _geodetic_deg(geo_re: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(alt_km, lon_deg 0-360, lat_deg) WGS-84 of GEO Cartesian points in Re (NaN kept)."""
    out = np.full((geo_re.shape[0], 3), np.nan)
    ok = np.all(np.isfinite(geo_re), axis=1) & (np.abs(geo_re) < 1e30).all(axis=1)
    if np.any(ok):
        lat, lon, alt = geodetic_from_geo(geo_re[ok] * IRBEM_RE_KM * 1000.0)
        out[ok, 0] = alt / 1000.0
        out[ok, 1] = np.mod(np.degrees(lon), 360.0)
        out[ok, 2] = np.degrees(lat)
    return out[:, 0], out[:, 1], out[:, 2]


def _foot_points_at(
    ticks: object, loci: object, alt_km: FloatArray, hemi: np.ndarray
) -> tuple[FloatArray, FloatArray]:
    """IRBEM find_foot_point1 per point with its own stop altitude (km) and hemisphere (+1 N, -1 S).

    Returns (|B| nT (K,), GDZ alt km / lat / lon deg (K, 3)); NaN where IRBEM fails
    or the altitude is not finite.
    """
    import ctypes

    import spacepy.irbempy as ib

    d = ib.prep_irbem(ticks, loci, extMag="0", options=[1, 0, 3, 0, 0])
    opts = (ib.int4 * 5)(1, 0, 3, 0, 0)
    n = alt_km.shape[0]
    b = np.full(n, np.nan)
    gdz = np.full((n, 3), np.nan)
    xf = np.empty(3)
    bf = np.empty(3)
    bm = np.empty((), np.float64)
    p3 = ctypes.POINTER(ib.real8 * 3)
    for i in np.flatnonzero(np.isfinite(alt_km)):
        ib.irbemlib.find_foot_point1(
            ib.int4(d["kext"]),
            opts,
            ib.int4(d["sysaxes"]),
            ib.int4(d["iyearsat"][i]),
            ib.int4(d["idoysat"][i]),
            ib.real8(d["utsat"][i]),
            ib.real8(d["xin1"][i]),
            ib.real8(d["xin2"][i]),
            ib.real8(d["xin3"][i]),
            ib.real8(alt_km[i]),
            ib.int4(int(hemi[i])),
            d["magin"][:, i].ctypes.data_as(ctypes.POINTER(ib.real8 * 25)),
            xf.ctypes.data_as(p3),
            bf.ctypes.data_as(p3),
            bm.ctypes.data_as(ctypes.POINTER(ib.real8)),
        )
        b[i] = float(bm)
        gdz[i] = xf
    bad = ~(np.abs(b) < 1e30)
    b[bad] = np.nan
    gdz[bad] = np.nan
    gdz[np.abs(gdz) > 1e30] = np.nan
    return b, gdz


def _conjugate_mirror(
    ticks: object, eq_re: FloatArray, sc_r_km: FloatArray, cols: dict[str, FloatArray],
    other_north: np.ndarray, foot_r_km: dict[str, FloatArray],
) -> FloatArray:
    """GDZ (K, 3) of the conjugate mirror point (module doc); NaN = fill.

    ``eq_re`` (K, 3) GEO Re: the field lines' magnetic-equator points; ``sc_r_km`` the
    spacecraft's geocentric distance; ``other_north`` True where the other half of the
    line ends in the north; ``foot_r_km`` geocentric distance of the ``"north"`` and
    ``"south"`` 100 km foot points.
    """
    re = IRBEM_RE_KM
    bl, beq = cols["b_local_nT"], cols["eq_b_nT"]
    hemi = np.where(other_north, 1, -1)
    b_oth = np.where(other_north, cols["north_b_nT"], cols["south_b_nT"])
    b_own = np.where(other_north, cols["south_b_nT"], cols["north_b_nT"])
    r_oth = np.where(other_north, foot_r_km["north"], foot_r_km["south"])
    r_own = np.where(other_north, foot_r_km["south"], foot_r_km["north"])
    eq_r = np.linalg.norm(eq_re, axis=1) * re
    top = cols["eq_alt_km"] - 1.0
    ok = np.isfinite(bl) & np.isfinite(b_oth) & (bl < b_oth) & (bl > 1.001 * beq) & (top > 100.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        # 1. the spacecraft's place on its half, y = x^p, carried to the other half
        x_sc = np.log(sc_r_km / eq_r) / np.log(r_own / eq_r)
        p = np.log(np.log(bl / beq) / np.log(b_own / beq)) / np.log(x_sc)
        x_m = (np.log(bl / beq) / np.log(b_oth / beq)) ** (1.0 / p)
        h = eq_r * (r_oth / eq_r) ** x_m - (r_oth - _FOOT_ALT_KM)  # geodetic: less the foot's local radius
        h = np.where(np.isfinite(h), h, (re + _FOOT_ALT_KM) * (b_oth / bl) ** (1.0 / 3.0) - re)
    h = np.where(ok & np.isfinite(h), np.clip(h + MIRROR_MARGIN_KM, _FOOT_ALT_KM, top), np.nan)
    start, top_k = eq_re.copy(), top.copy()
    h_prev, b_prev = np.full(bl.shape, _FOOT_ALT_KM), b_oth
    best_b = np.full(bl.shape, np.nan)
    best_g = np.full((bl.shape[0], 3), np.nan)
    for _ in range(MIRROR_STEPS):
        b_new, g_new = _foot_points_at(ticks, _geo_loci(ticks, start), h, hemi)
        with np.errstate(invalid="ignore"):
            better = np.isfinite(b_new) & ~(np.abs(best_b / bl - 1.0) <= np.abs(b_new / bl - 1.0))
            above = np.isfinite(b_new) & (b_new < bl)  # 3. stopped short: start the next here
        best_b = np.where(better, b_new, best_b)
        best_g = np.where(better[:, None], g_new, best_g)
        start = np.where(above[:, None], _geo_re_of_gdz(np.where(above[:, None], g_new, 0.0)), start)
        top_k = np.where(above, g_new[:, 0] - 0.01, top_k)
        with np.errstate(invalid="ignore", divide="ignore"):
            # 2. secant in log B vs log r through the last two points of the line
            expo = np.log(b_prev / b_new) / np.log((re + h) / (re + h_prev))
            h_next = (re + h) * (b_new / bl) ** (1.0 / expo) - re
        h_next = np.where(np.isfinite(h_next) & (expo > 0.5), h_next, np.nan)
        h_prev, b_prev = h, b_new
        h = np.where(np.isfinite(h_next), np.clip(h_next, _FOOT_ALT_KM, top_k), np.nan)
    with np.errstate(invalid="ignore"):
        good = ok & (np.abs(best_b / bl - 1.0) <= MIRROR_TOL)
    return np.where(good[:, None], best_g, np.nan)


def _chunk_columns(t: FloatArray, r: FloatArray) -> tuple[dict[str, FloatArray], dict[str, float]]:
    """IRBEM results (column name -> (K,)) and wall times of one chunk of finite points."""
    import spacepy.irbempy as ib

    ticks, loci = irbem_inputs(t, r)
    c0 = time.perf_counter()
    lm = ib.get_Lm(ticks, loci, [90.0], extMag="0", intMag="IGRF")
    c1 = time.perf_counter()
    eq = ib.find_magequator(ticks, loci, extMag="0")
    c2 = time.perf_counter()
    cols: dict[str, FloatArray] = {}
    cols["l_shell"] = np.abs(_nan_fill(lm["Lm"]))
    cols["b_local_nT"] = _nan_fill(lm["Blocal"])
    cols["mlt_h"] = _nan_fill(lm["MLT"])
    cols["eq_b_nT"] = _nan_fill(eq["Bmin"])
    eq_re = np.asarray(eq["loci"].data, dtype=np.float64).reshape(-1, 3)
    eq_ok = np.all(np.isfinite(eq_re) & (np.abs(eq_re) < 1e30), axis=1)
    eq_re = np.where(eq_ok[:, None], eq_re, np.nan)
    cols["eq_alt_km"], cols["eq_lon_deg"], cols["eq_lat_deg"] = _geodetic_deg(eq_re)
    sc_m = gei_to_geo(r, t)
    sc_re = sc_m / (IRBEM_RE_KM * 1000.0)
    with np.errstate(invalid="ignore"):
        north_half = np.degrees(geodetic_from_geo(sc_m)[0]) > cols["eq_lat_deg"]  # False where eq unknown
    south_half = ~north_half & eq_ok
    foot_r_km: dict[str, FloatArray] = {}
    for pre, hemi, own in (("north", 1, north_half), ("south", -1, south_half)):
        start = np.where((own | ~eq_ok)[:, None], sc_re, eq_re)  # module doc: own half from the spacecraft
        b, gdz = _foot_points_at(ticks, _geo_loci(ticks, start), np.full(t.shape[0], _FOOT_ALT_KM),
                                 np.full(t.shape[0], hemi))
        cols[f"{pre}_b_nT"] = b
        cols[f"{pre}_alt_km"] = gdz[:, 0]
        cols[f"{pre}_lat_deg"] = gdz[:, 1]
        cols[f"{pre}_lon_deg"] = np.mod(gdz[:, 2], 360.0)
        foot_r_km[pre] = np.linalg.norm(_geo_re_of_gdz(np.nan_to_num(gdz)), axis=1) * IRBEM_RE_KM
        foot_r_km[pre][~np.isfinite(b)] = np.nan
    c3 = time.perf_counter()
    sc_r_km = np.linalg.norm(sc_m, axis=1) / 1000.0
    mg = _conjugate_mirror(ticks, eq_re, sc_r_km, cols, south_half, foot_r_km)
    cols["mirror_alt_km"], cols["mirror_lat_deg"] = mg[:, 0], mg[:, 1]
    cols["mirror_lon_deg"] = np.mod(mg[:, 2], 360.0)
    c4 = time.perf_counter()
    secs = {"get_Lm": c1 - c0, "find_magequator": c2 - c1, "find_footpoint": c3 - c2,
            "conjugate_mirror": c4 - c3}
    return cols, secs


def field_line_columns(
    t_s: ArrayLike, r_gei_m: ArrayLike, *, chunk: int = 2000, workers: int = 1
) -> FieldLineColumns:
    """IRBEM field-line quantities (module doc) at ``r_gei_m`` (N, 3) m GEI, times ``t_s`` (N,).

    Rows with a non-finite time or position are NaN without calling IRBEM.  ``workers``
    > 1 spreads the chunks over that many processes (``concurrent.futures``); the
    results do not depend on it.  ``seconds`` sums the per-call times over chunks
    (CPU-side, so with workers > 1 it exceeds the wall time).
    """
    t = as_time_stack(t_s)
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    if r.shape[0] != t.shape[0]:
        raise ValueError(f"r_gei_m: {r.shape[0]} positions but {t.shape[0]} times in t_s")
    if chunk < 1:
        raise ValueError(f"chunk: expected >= 1, got {chunk}")
    if workers < 1:
        raise ValueError(f"workers: expected >= 1, got {workers}")
    n = t.shape[0]
    names = [f.name for f in FieldLineColumns.__dataclass_fields__.values() if f.name != "seconds"]
    cols = {k: np.full(n, np.nan) for k in names}
    secs = {"get_Lm": 0.0, "find_magequator": 0.0, "find_footpoint": 0.0, "conjugate_mirror": 0.0}
    good = np.flatnonzero(np.isfinite(t) & np.all(np.isfinite(r), axis=1))
    # equal parts of at most ``chunk`` points, a multiple of ``workers`` of them so every
    # process gets the same share (the wall time is the busiest worker's)
    n_parts = -(-good.size // chunk)
    if workers > 1:
        n_parts = workers * -(-max(n_parts, 2 * workers) // workers)
    parts = [p for p in np.array_split(good, max(n_parts, 1)) if p.size]
    if workers == 1 or len(parts) < 2:
        results = [_chunk_columns(t[idx], r[idx]) for idx in parts]
    else:
        from concurrent.futures import ProcessPoolExecutor

        import spacepy.irbempy  # noqa: F401  - once here, before the workers: its first import
        # writes SpacePy's configuration file, which concurrent first imports would race on

        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(_chunk_columns, [t[idx] for idx in parts], [r[idx] for idx in parts]))
    for idx, (part_cols, part_secs) in zip(parts, results, strict=True):
        for k, v in part_cols.items():
            cols[k][idx] = v
        for name, sec in part_secs.items():
            secs[name] += sec
    return FieldLineColumns(**cols, seconds=secs)
