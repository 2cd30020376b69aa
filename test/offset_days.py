"""Telemetry days with a known in-track ephemeris time offset (seed 000 Appendix B).

A SYNTHETIC low orbit of the re-entry year (the reentry scenario's elements,
~400 km).  The true position is ``propagate(tle, t)``; the PS ephemeris is the
same orbit at ``t - offset(t)`` (it lags by ``offset``, the convention of
:mod:`sampex_att_ros.core.ground.time_offset`), with the onboard-model field at
that position.  The magnetometer measures the IGRF of date (degree 13) at the TRUE
position, rotated into a slowly spinning body frame, plus seeded Gaussian noise
per axis (``tam_noise_nT``) and an optional constant bias.  With
``rod_field_rms_nT`` > 0 the torque rods add ``C m(t)`` (seed 000 Appendix B): m is
a commanded dipole mostly on body Y that follows the spin with random amplitude
(seeded), C a fixed coupling matrix chosen here (not the simulator's), scaled so
the rod field has that rms; the MTA stream carries m.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.astro.eclipse import in_eclipse
from sampex_att_ros.core.astro.ephemeris import Tle, geodetic_from_gei, propagate, synthetic_sampex_tle
from sampex_att_ros.core.astro.geomag import OnboardFieldModel, igrf_gei
from sampex_att_ros.core.astro.sun import sun_direction_gei, sun_distance_m
from sampex_att_ros.core.astro.timescale import utc_from_ydoy
from sampex_att_ros.core.streams.records import MtaSamples, PsSets, TamSamples
from sampex_att_ros.io.telemetry_streams import TelemetryStreams


def reentry_year_tle(t0: float) -> Tle:
    """The SYNTHETIC ~400 km orbit of these days (the reentry scenario's elements), epoch ``t0``."""
    return synthetic_sampex_tle(t0, raan_deg=220.0, argp_deg=90.0, eccentricity=0.001,
                                mean_motion_rev_per_day=15.55, bstar_per_earth_radius=2.0e-4)


def offset_day(
    year: int = 2012,
    doy: int = 270,
    *,
    hours: float = 24.0,
    offset_s: float = 30.0,
    drift_s_per_day: float = 0.0,
    accel_s_per_day2: float = 0.0,
    tam_noise_nT: float = 100.0,
    tam_bias_nT: float = 150.0,
    rod_field_rms_nT: float = 0.0,
    seed: int = 0,
) -> tuple[TelemetryStreams, float]:
    """(streams with ps, tam (and mta), day start t_s).

    offset(t) = offset_s + drift tau + accel tau^2, tau = (t - t0) / day.
    """
    t0 = float(utc_from_ydoy(year, doy, 0.0)[0])
    tle = reentry_year_tle(t0)
    n_ps = int(hours * 600)
    t_ps = t0 + 3.0 + 6.0 * np.arange(n_ps, dtype=np.float64)
    tau = (t_ps - t0) / 86400.0
    off = offset_s + drift_s_per_day * tau + accel_s_per_day2 * tau**2
    r, v = propagate(tle, t_ps - off)
    lat, lon, alt = geodetic_from_gei(r, t_ps)
    sun = sun_direction_gei(t_ps)
    ps = PsSets(
        t_s=t_ps,
        sequence=np.arange(n_ps, dtype=np.int64),
        r_gei_m=r,
        v_gei_mps=v,
        lat_rad=lat,
        lon_rad=lon,
        alt_m=alt,
        b_model_gei_T=OnboardFieldModel().field_gei(r, t_ps),
        sun_gei=sun,
        in_eclipse=in_eclipse(r, sun, sun_distance_m(t_ps)),
    )
    t_tam = t0 + 1.0 + 5.0 * np.arange(int(hours * 720), dtype=np.float64)
    r_true, _ = propagate(tle, t_tam)
    rng = np.random.default_rng(seed)
    rot = Rotation.from_rotvec(np.outer(0.1053 * (t_tam - t0), [0.0, 1.0, 0.0]))
    b_body = rot.inv().apply(igrf_gei(r_true, t_tam))
    b_body += (rng.normal(0.0, tam_noise_nT, b_body.shape) + tam_bias_nT) * 1e-9
    mta = None
    if rod_field_rms_nT > 0.0:
        phase = 0.1053 * (t_tam - t0)
        amp = np.abs(np.cumsum(rng.normal(0.0, 0.05, t_tam.size))) + 1.0
        m = np.stack(
            [0.3 * amp * np.cos(phase), amp * np.sign(np.sin(phase / 7.0)), 0.3 * amp * np.sin(phase)], axis=1
        )
        coupling = np.array([[-1.0, 0.2, 0.1], [0.3, 2.0, -0.2], [0.1, -0.1, -1.0]])
        rod = m @ coupling.T
        rod *= rod_field_rms_nT / np.sqrt(np.mean(np.sum(rod**2, axis=1)))
        b_body += rod * 1e-9
        mta = MtaSamples(t_s=t_tam.copy(), dipole_body_Am2=m)
    return TelemetryStreams(ps=ps, tam=TamSamples(t_s=t_tam, b_body_T=b_body), mta=mta), t0
