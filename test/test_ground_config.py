"""GroundConfig: the seed's numbers as defaults, every field a described parameter, bad values named."""

from __future__ import annotations

import pytest

from sampex_att_ros.core.errors import ConfigError
from sampex_att_ros.core.ground.config import GroundConfig


def test_defaults_are_the_seed_values() -> None:
    c = GroundConfig()
    # seed 000 section 5: 1800 s, 5 s, 10 deg; section 6: 6 s, 1100 s, 2.5 deg, 0.1053 rad/s;
    # section 3: RS midpoint = stamp + 3 s, 6 s cadence; DESIGN section 3: boresight +Z, sunline +Y
    assert (c.sunline_max_age_s, c.mf_max_age_s, c.min_sun_b_deg) == (1800.0, 5.0, 10.0)
    assert (c.spin_max_update_gap_s, c.spin_long_gap_s, c.spin_axis_tol_deg) == (6.0, 1100.0, 2.5)
    assert c.spin_rate_rps == 0.1053 and c.spin_axis_body == (0.0, 1.0, 0.0)
    assert (c.rs_midpoint_offset_s, c.rs_period_s) == (3.0, 6.0)
    assert c.boresight_body == (0.0, 0.0, 1.0) and c.nominal_sun_body == (0.0, 1.0, 0.0)
    assert all(s.description for s in GroundConfig.specs())


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"algorithm": "auto"}, r"GroundConfig.algorithm: expected one of table, non_spin, spin"),
    ({"mf_max_age_s": -1.0}, r"GroundConfig.mf_max_age_s: expected a finite number >= 0"),
    ({"boresight_body": (0.0, 0.0, 0.0)}, r"GroundConfig.boresight_body: expected a non-zero 3-vector"),
    ({"boresight_body": (0.0, 1.0)}, r"GroundConfig.boresight_body: expected 3 numbers"),
    ({"spin_long_gap_s": 5.0}, r"GroundConfig.spin_long_gap_s: expected >= spin_max_update_gap_s"),
    ({"rs_jitter_max_s": 6.0}, r"GroundConfig.rs_jitter_max_s: expected < rs_period_s"),
])
def test_bad_values_name_the_field(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        GroundConfig(**kwargs)  # type: ignore[arg-type]


def test_from_mapping_names_unknown_keys() -> None:
    with pytest.raises(ConfigError, match=r"ground_correction.yaml: unknown parameter\(s\) as_gap"):
        GroundConfig.from_mapping({"as_gap": 1.0}, source="ground_correction.yaml")
