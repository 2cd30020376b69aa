"""Hand-built telemetry for the ground-correction tests, with a truth known in closed form.

The truth attitude turns at a constant rate about one body axis from ``q0`` (a
geodesic, so slerp between two truth attitudes is the truth in between, and the
rotation across a gap is known exactly); ``q0`` points body +Y at the sun.  Every
vector is exact (no noise): the measured field is the model field rotated into the
body by the truth, so TRIAD returns the truth.  Built with scipy only, never with the
code under test.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.astro.timescale import utc_from_ydoy
from sampex_att_ros.core.streams.records import AsSets, PsSets, RsSets, TamSamples

SUN_GEI = np.array([0.0, 0.6, 0.8])
R_GEI_M = np.array([7.0e6, 0.0, 0.0])



def day_start(year: int, doy: int) -> float:
    return float(utc_from_ydoy(year, doy, 0.0)[0])


def field_at_angle(angle_deg: float) -> np.ndarray:
    """Field (T, GEI), 3e-5 T, at ``angle_deg`` from :data:`SUN_GEI` toward GEI +X."""
    a = float(np.radians(angle_deg))
    perp = np.array([1.0, 0.0, 0.0])
    return np.asarray(3.0e-5 * (np.cos(a) * SUN_GEI + np.sin(a) * perp))


#: The default model field: 60 deg from the sun.
B_NORMAL_GEI_T = field_at_angle(60.0)


def q0_sun_on_y() -> Rotation:
    """A body-to-GEI rotation taking body +Y to the sun."""
    r, _ = Rotation.align_vectors([SUN_GEI], [[0.0, 1.0, 0.0]])
    return r


@dataclass
class Truth:
    t0_s: float
    rate_rps: float
    axis_body: tuple[float, float, float] = (0.0, 1.0, 0.0)

    def rot(self, t_s: np.ndarray) -> Rotation:
        dt = np.atleast_1d(np.asarray(t_s, dtype=float)) - self.t0_s
        ax = np.asarray(self.axis_body) / np.linalg.norm(self.axis_body)
        return q0_sun_on_y() * Rotation.from_rotvec(np.outer(dt * self.rate_rps, ax))

    def q(self, t_s: np.ndarray) -> np.ndarray:
        return np.asarray(self.rot(t_s).as_quat())


def ps_sets(t_s: np.ndarray, field: Callable[[float], np.ndarray] | None = None) -> PsSets:
    t = np.asarray(t_s, dtype=float)
    n = t.shape[0]
    b = np.array([field(x) if field else B_NORMAL_GEI_T for x in t]).reshape(n, 3)
    return PsSets(t_s=t, sequence=np.arange(n, dtype=np.int64), r_gei_m=np.tile(R_GEI_M, (n, 1)),
                  v_gei_mps=np.tile([0.0, 7.5e3, 0.0], (n, 1)), lat_rad=np.zeros(n),
                  lon_rad=np.zeros(n), alt_m=np.full(n, 6.0e5), b_model_gei_T=b,
                  sun_gei=np.tile(SUN_GEI, (n, 1)), in_eclipse=np.zeros(n, dtype=bool))


def mf_sets(truth: Truth, t_s: np.ndarray, field: Callable[[float], np.ndarray] | None = None
            ) -> TamSamples:
    t = np.asarray(t_s, dtype=float)
    b = np.array([field(x) if field else B_NORMAL_GEI_T for x in t]).reshape(-1, 3)
    return TamSamples(t_s=t, b_body_T=np.asarray(truth.rot(t).apply(b, inverse=True)) if t.size
                      else np.empty((0, 3)))


def as_sets(truth: Truth, t_s: np.ndarray) -> AsSets:
    t = np.asarray(t_s, dtype=float)
    return AsSets(t_s=t, q_gei_body=truth.q(t) if t.size else np.empty((0, 4)))


def rs_sets(stamps_s: np.ndarray) -> RsSets:
    t = np.asarray(stamps_s, dtype=float)
    return RsSets(t_s=t, sequence=np.arange(t.shape[0], dtype=np.int64),
                  counts=np.zeros((t.shape[0], 2)))


def angle_deg(q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """Rotation angle (deg) between quaternion stacks, NaN rows stay NaN."""
    out = np.full(len(q_a), np.nan)
    ok = np.all(np.isfinite(q_a), axis=1) & np.all(np.isfinite(q_b), axis=1)
    if ok.any():
        out[ok] = np.degrees((Rotation.from_quat(q_a[ok]).inv() * Rotation.from_quat(q_b[ok])).magnitude())
    return out
