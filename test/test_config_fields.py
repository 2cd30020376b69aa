"""The configuration mixin: fields declared once with param(), checks derived from them."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from sampex_att_ros.core.config_fields import Config, param
from sampex_att_ros.core.errors import ConfigError


@dataclass(frozen=True)
class _Demo(Config):
    tau_s: float = param(5.0, unit="s", lo=0.0, lo_open=True, description="time constant")
    count: int = param(3, lo=1, description="how many")
    mode: str = param("full", choices=("full", "no_b"), description="mode")
    on: bool = param(True, description="switch")
    inertia_kgm2: tuple[float, ...] = param((17.0, 15.0, 17.0), unit="kg m^2", lo=0.0, lo_open=True,
                                            description="principal inertias")


def test_defaults_and_conversion() -> None:
    c = _Demo(tau_s=1, inertia_kgm2=[1, 2, 3])  # type: ignore[arg-type]
    assert c.tau_s == 1.0 and isinstance(c.tau_s, float)
    assert c.inertia_kgm2 == (1.0, 2.0, 3.0)
    assert _Demo.names() == ("tau_s", "count", "mode", "on", "inertia_kgm2")
    spec = {s.name: s for s in _Demo.specs()}
    assert spec["tau_s"].unit == "s" and spec["tau_s"].constraints() == "a finite number > 0"
    assert spec["inertia_kgm2"].kind == "vector" and spec["inertia_kgm2"].length == 3
    assert c.as_mapping()["inertia_kgm2"] == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"tau_s": 0.0}, r"_Demo.tau_s: expected a finite number > 0, got 0.0"),
    ({"tau_s": float("nan")}, r"_Demo.tau_s: expected a finite number > 0"),
    ({"tau_s": True}, r"_Demo.tau_s: expected a number, got True"),
    ({"count": 1.5}, r"_Demo.count: expected an integer"),
    ({"mode": "fast"}, r"_Demo.mode: expected one of full, no_b"),
    ({"mode": False}, r"booleans"),
    ({"on": 1}, r"_Demo.on: expected bool, got 1 \(int\)"),
    ({"inertia_kgm2": (1.0, 2.0)}, r"expected 3 numbers"),
    ({"inertia_kgm2": (1.0, -2.0, 3.0)}, r"expected finite numbers > 0"),
])
def test_bad_values_name_the_field(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        _Demo(**kwargs)  # type: ignore[arg-type]


def test_from_mapping_names_unknown_keys_and_source() -> None:
    with pytest.raises(ConfigError, match=r"file x: unknown parameter\(s\) tua_s"):
        _Demo.from_mapping({"tua_s": 1.0}, source="file x")
    with pytest.raises(ConfigError, match=r"file x: _Demo.count: expected an integer >= 1"):
        _Demo.from_mapping({"count": 0}, source="file x")
    assert _Demo.from_mapping({"count": 7}).count == 7
