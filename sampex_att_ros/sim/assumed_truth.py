"""The spacecraft constants a filter needs, as the simulator assumed them ("assumed truth").

The RTSF (seed 002 sections 3-4) needs the inertia tensor, the wheel inertia (h =
I_whl w_whl along +Y) and, to use the raw MF sets, the torque-rod-to-TAM coupling (seed
000 Appendix B: the ACS "corrected the magnetometer values via a known linear
combination" of the rod currents; the MDFs lack them, the RTSF had the torquer
telemetry).  A simulated bag publishes the values the simulator used, in the bag
metadata (rosbag2 ``custom_data`` key :data:`ASSUMED_TRUTH_KEY`, a JSON object; read it
back with :func:`sampex_att_ros.io.telemetry_bag.read_bag_metadata`), so a filter can be
run with them; by default a filter uses its own, deliberately mismatched configuration.

Fields (SI): inertia_kgm2 (3x3, body), wheel_inertia_kgm2, wheel_speed_nominal_rps,
rod_to_tam_T_per_Am2 (3x3: raw MF field += C m_true), mta_dipole_matrix (3x3: m_true =
M m_telemetered), wheel_telemetry_scale (sign x conversion factor: telemetered = s w +
noise), wheel_noise_rps, tam_noise_T, fss_quantum_rad, playback_period_s.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .scenarios import Scenario

__all__ = ["ASSUMED_TRUTH_KEY", "assumed_truth_record"]

ASSUMED_TRUTH_KEY = "sampex_att_ros.assumed_truth"
"""rosbag2 metadata custom_data key of the JSON record."""


def _matrix(m: Any) -> list[list[float]]:
    return [[float(v) for v in row] for row in np.asarray(m, dtype=np.float64)]


def assumed_truth_record(scenario: Scenario) -> dict[str, Any]:
    """The assumed-truth constants of ``scenario`` (module docstring), JSON-ready."""
    sc = scenario.spacecraft
    sens = scenario.sensors
    return {
        "scenario": scenario.name,
        "note": "ASSUMED simulator truth; estimators default to their own configuration",
        "inertia_kgm2": _matrix(sc.inertia()),
        "wheel_inertia_kgm2": float(sc.wheel_inertia_kgm2),
        "wheel_speed_nominal_rps": float(sc.wheel_speed_nominal_rps),
        "rod_to_tam_T_per_Am2": _matrix(sens.tam.coupling()),
        "rod_compensation_residual": float(sens.tam.rod_compensation_residual),
        "mta_dipole_matrix": _matrix(sens.mta.dipole_matrix()),
        "wheel_telemetry_scale": float(sens.wheel.sign * sens.wheel.scale),
        "wheel_telemetry_hold_first": bool(sens.wheel.hold_first),
        "wheel_noise_rps": float(sens.wheel.noise_rps),
        "tam_noise_T": float(sens.tam.noise_T),
        "fss_quantum_rad": float(np.deg2rad(sens.fss.quantum_deg)),
        "playback_period_s": float(scenario.telemetry.playback_period_s),
    }
