"""`sampex-att process BAG --out BAG2`: the ACS without ROS, written into a new bag."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sampex_att_ros.commands.cli import main
from sampex_att_ros.core.acs.config import AcsConfig
from sampex_att_ros.core.acs.stream import acs_from_streams
from sampex_att_ros.core.errors import AcsConfigError, ParamsFileError
from sampex_att_ros.core.streams.records import FssSamples, PsSets, TamSamples
from sampex_att_ros.io.bags import open_bag_reader
from sampex_att_ros.io.streams import stream
from sampex_att_ros.io.telemetry_bag import read_telemetry_bag, write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams
from sampex_att_ros.params.files import config_from_params_file

T0 = 710_553_600.0


def _streams(n: int = 400) -> TelemetryStreams:
    """A rotating attitude (0.01 rad/s about the sunline), sun along GEI X, a turning field,
    with an eclipse and a near co-alignment stretch (coast)."""
    t = T0 + 5.0 * np.arange(n)
    rot = Rotation.from_rotvec([0.0, 0.0, -np.pi / 2]) * Rotation.from_rotvec(
        np.outer(0.01 * (t - T0), [0.0, 1.0, 0.0]))
    ps_t = T0 - 2.0 + 6.0 * np.arange(int(n * 5 / 6) + 2)
    m = ps_t.size

    def field(tt: np.ndarray) -> np.ndarray:
        ph = 2 * np.pi * (tt - T0) / 1500.0
        return 3e-5 * np.stack([np.cos(ph), 0.6 * np.sin(ph), 0.2 + 0 * ph], axis=1)

    ecl_ps = (ps_t > T0 + 600) & (ps_t < T0 + 900)
    ps = PsSets(t_s=ps_t, sequence=np.arange(m), r_gei_m=np.ones((m, 3)), v_gei_mps=np.ones((m, 3)),
                lat_rad=np.zeros(m), lon_rad=np.zeros(m), alt_m=np.zeros(m), b_model_gei_T=field(ps_t),
                sun_gei=np.tile([1.0, 0.0, 0.0], (m, 1)), in_eclipse=ecl_ps)
    sun_b = rot.apply(np.tile([1.0, 0.0, 0.0], (n, 1)), inverse=True)
    present = ~((t > T0 + 600) & (t < T0 + 900))
    fss = FssSamples(t_s=t, sun_present=present, alpha_rad=np.zeros(n), beta_rad=np.zeros(n),
                     sun_body=np.where(present[:, None], sun_b, 0.0))
    tam = TamSamples(t_s=t.copy(), b_body_T=rot.apply(field(t), inverse=True))
    return TelemetryStreams(fss=fss, tam=tam, ps=ps)


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("process") / "in"
    write_telemetry_bag(path, _streams())
    return path


def test_process_writes_acs_topics_equal_to_the_core_batch(bag: Path, tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["process", str(bag), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "/acs/attitude" in printed and "acs_triad: " in printed
    s = read_telemetry_bag(bag)
    assert s.fss is not None and s.tam is not None and s.ps is not None
    want = acs_from_streams(s.fss, s.tam, s.ps, AcsConfig())
    assert want.coast.any() and (~want.coast).any() and want.in_eclipse.any()
    with open_bag_reader(out) as r, open_bag_reader(bag) as r_in:
        for topic, info in r_in.topics.items():  # inputs copied unchanged
            assert r.topics[topic].count == info.count
            assert [m.data for m in r.messages([topic])] == [m.data for m in r_in.messages([topic])]
        att = [r.deserialize(m) for m in r.messages(["/acs/attitude"])]
        st = [r.deserialize(m) for m in r.messages(["/acs/status"])]
        bag_times = [m.t_ns for m in r.messages(["/acs/attitude"])]
    got = stream("as_sets").from_messages(att)
    np.testing.assert_array_equal(got.t_s, want.as_sets().t_s)
    np.testing.assert_array_equal(got.q_gei_body, want.as_sets().q_gei_body)
    assert bag_times == [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in att]
    status = stream("acs_status").from_messages(st)
    np.testing.assert_array_equal(status.t_s, want.t_s)
    np.testing.assert_array_equal(status.coast, want.coast)
    np.testing.assert_array_equal(status.reason, want.reason)
    np.testing.assert_array_equal(status.sun_b_angle_rad, want.sun_b_angle_rad)


def test_process_no_gating_and_params_file(bag: Path, tmp_path: Path) -> None:
    params = tmp_path / "p.yaml"
    params.write_text("acs_triad:\n  ros__parameters:\n    use_sim_time: true\n    as_threshold_deg: 3.0\n")
    assert main(["process", str(bag), "--out", str(tmp_path / "a"), "--params", str(params)]) == 0
    no_gating = ["--set", "acs_triad.gating_enabled=false"]
    assert main(["process", str(bag), "--out", str(tmp_path / "b"), *no_gating]) == 0
    assert main(["process", str(bag), "--out", str(tmp_path / "c")]) == 0
    with open_bag_reader(tmp_path / "a") as a, open_bag_reader(tmp_path / "c") as c, \
            open_bag_reader(tmp_path / "b") as b:
        assert a.topics["/acs/attitude"].count < c.topics["/acs/attitude"].count
        st_b = stream("acs_status").from_messages([b.deserialize(m) for m in b.messages(["/acs/status"])])
        st_c = stream("acs_status").from_messages([c.deserialize(m) for m in c.messages(["/acs/status"])])
    assert np.count_nonzero(st_b.coast) < np.count_nonzero(st_c.coast)


def test_process_refuses_existing_output_and_bag_without_tam(bag: Path, tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "exists"
    out.mkdir()
    assert main(["process", str(bag), "--out", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
    no_tam = tmp_path / "no_tam"
    s = _streams(20)
    write_telemetry_bag(no_tam, TelemetryStreams(fss=s.fss, ps=s.ps))
    assert main(["process", str(no_tam), "--out", str(tmp_path / "x")]) == 2
    assert "/sampex/tam" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    assert main(["process", str(tmp_path / "missing"), "--out", str(tmp_path / "y")]) == 2


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("    coast_sunlit_deg: abc\n", "AcsConfig.coast_sunlit_deg: expected a number, got 'abc' (str)"),
        ('    gating_enabled: "no"\n', "AcsConfig.gating_enabled: expected bool, got 'no' (str)"),
        ("    spin_mode: on\n", "got True (bool) (YAML reads unquoted on/off/yes/no as booleans"),
        ("    coast_sunlt_deg: 6.0\n", "unknown ACS parameter(s) coast_sunlt_deg"),
        ("    as_threshold_deg: [1.0\n", "invalid YAML at line "),
    ],
)
def test_bad_params_file_is_one_line_exit_2_and_writes_nothing(
    bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], body: str, expected: str
) -> None:
    params = tmp_path / "bad.yaml"
    params.write_text("acs_triad:\n  ros__parameters:\n    use_sim_time: true\n    qos_depth: 10\n"
                      "    consumer_name: x\n" + body)
    out = tmp_path / "out"
    assert main(["process", str(bag), "--out", str(out), "--params", str(params)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert expected in err and str(params) in err, err
    assert not out.exists()


def test_shipped_params_file_gives_the_defaults() -> None:
    shipped = Path(__file__).resolve().parents[1] / "config/acs_triad.yaml"
    assert config_from_params_file(AcsConfig, shipped, node="acs_triad") == AcsConfig()


def test_params_file_sections_merge_as_rcl_does(tmp_path: Path) -> None:
    params = tmp_path / "p.yaml"
    # /** applies to every node (rcl merges it); the node's own section wins; ROS-standard keys
    # (start_type_description_service, qos_overrides.*) and /** keys for other nodes are skipped
    params.write_text(
        "/**:\n  ros__parameters:\n    use_sim_time: true\n    as_threshold_deg: 2.5\n"
        "    spin_interval_s: 5.0\n    rate: 4.0\n"
        "/acs_triad:\n  ros__parameters:\n    spin_interval_s: 4.0\n    fss_max_age_s: 3.0\n"
        "acs_triad:\n  ros__parameters:\n    start_type_description_service: false\n"
        "    qos_overrides:\n      /sampex/tam:\n        subscription:\n          depth: 5\n"
        "    fss_max_age_s: 2.0\n    qos_depth: 10\n")
    cfg = config_from_params_file(AcsConfig, params, node="acs_triad")
    assert cfg == dataclasses.replace(AcsConfig(), as_threshold_deg=2.5, spin_interval_s=4.0,
                                      fss_max_age_s=2.0)
    only_wildcard = tmp_path / "w.yaml"
    only_wildcard.write_text("/**:\n  ros__parameters:\n    max_time_jump_s: 20.0\n")
    assert config_from_params_file(AcsConfig, only_wildcard, node="acs_triad").max_time_jump_s == 20.0
    # an unknown key in the node's own section is still an error; a bad /** value too
    bad = tmp_path / "b.yaml"
    bad.write_text("/acs_triad:\n  ros__parameters:\n    rate: 4.0\n")
    with pytest.raises(AcsConfigError, match="unknown ACS parameter"):
        config_from_params_file(AcsConfig, bad, node="acs_triad")
    bad.write_text("/**:\n  ros__parameters:\n    as_threshold_deg: .inf\n")
    with pytest.raises(AcsConfigError, match="as_threshold_deg: expected a finite number"):
        config_from_params_file(AcsConfig, bad, node="acs_triad")
    none = tmp_path / "n.yaml"
    none.write_text("player:\n  ros__parameters:\n    rate: 4.0\n")
    with pytest.raises(ParamsFileError, match="no 'acs_triad: ros__parameters:'"):
        config_from_params_file(AcsConfig, none, node="acs_triad")


def test_process_single_tam_sample_is_not_dropped(tmp_path: Path) -> None:
    s = _streams(40)
    assert s.tam is not None
    one = TamSamples(t_s=s.tam.t_s[10:11].copy(), b_body_T=s.tam.b_body_T[10:11].copy())
    out = acs_from_streams(s.fss, one, s.ps, AcsConfig())  # type: ignore[arg-type]
    assert len(out) == 1 and not out.dropped[0] and not out.coast[0] and out.emit[0]
