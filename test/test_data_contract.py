"""The data contract: one stream table; truth read without the simulator; every command that
takes a bag takes an MDF set-table directory too."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from ros_helpers import REPO

from sampex_att_ros.commands.cli import main
from sampex_att_ros.io.sources import open_source
from sampex_att_ros.io.streams import stream, streams, topic_types
from sampex_att_ros.io.telemetry_bag import read_streams

BAG = REPO / "bags" / "default.mcap"


def test_one_row_per_stream_and_topic() -> None:
    names = [s.name for s in streams()]
    topics = [s.topic for s in streams()]
    assert len(set(names)) == len(names) and len(set(topics)) == len(topics)
    assert {s.topic: s.msgtype for s in streams()} == topic_types()
    for s in streams():
        assert s.topic.startswith("/") and s.role in ("telemetry", "truth", "estimate")
        assert stream(s.name) is s


def test_the_architecture_page_lists_the_stream_table() -> None:
    """docs/ARCHITECTURE.md's stream table is :func:`streams` (estimator rows from the registry)."""
    text = (REPO / "docs" / "ARCHITECTURE.md").read_text()
    table = text[text.index("| stream | topic | message type | record |"):].split("\n\n")[0]
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in table.splitlines()[2:]]
    assert rows == [[s.name, s.topic, s.msgtype, s.record.__name__] for s in streams()]


def test_reading_truth_does_not_load_the_simulator() -> None:
    code = ("import sys; from sampex_att_ros.io.sources import open_source; "
            "from sampex_att_ros.io.telemetry_bag import read_streams; "
            f"s = read_streams(open_source({str(BAG)!r}), ['truth', 'events', 'rs_truth']); "
            "assert len(s['truth']) > 0 and s['events']; "
            "loaded = [m for m in sys.modules if m.startswith('sampex_att_ros.sim')]; "
            "assert not loaded, loaded")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          check=False, cwd=str(REPO))
    assert proc.returncode == 0, proc.stderr


def test_process_takes_an_mdf_directory(tmp_path: Path) -> None:
    mdf = tmp_path / "mdf"
    assert main(["simulate", "--scenario", "eclipse", "--hours", "0.5", "--out", str(tmp_path / "bag"),
                 "--mdf", str(mdf)]) == 0
    assert main(["process", str(mdf), "--out", str(tmp_path / "from_mdf")]) == 0
    assert main(["process", str(tmp_path / "bag"), "--out", str(tmp_path / "from_bag")]) == 0
    with open_source(tmp_path / "from_mdf") as src_a, open_source(tmp_path / "from_bag") as src_b:
        a = read_streams(src_a, ["acs_attitude", "ground_attitude", "rtsf_state"])
        b = read_streams(src_b, ["acs_attitude", "ground_attitude", "rtsf_state"])
    assert len(a["acs_attitude"]) > 10 and len(a["ground_attitude"]) > 100 and len(a["rtsf_state"]) > 100
    # the MDF tables round values to their printed digits: the same records, close values
    for name in a:
        np.testing.assert_allclose(a[name].t_s, b[name].t_s, atol=1e-3)
