"""Reading the telemetry streams of a bag or of an MDF set-table directory (commands)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from ..io.errors import IoError
from ..io.telemetry_bag import STREAM_TOPICS, TelemetryStreams, read_telemetry_bag

__all__ = ["read_streams"]


def read_streams(path: Path, names: Iterable[str]) -> TelemetryStreams:
    """Streams ``names`` (TelemetryStreams fields) of a bag or an MDF directory at ``path``."""
    from ..io.mdf import read_mdf
    from ..io.sources import is_mdf_directory

    if not path.exists():
        raise IoError(f"{path}: no such bag or MDF directory")
    if is_mdf_directory(path):
        return read_mdf(path)
    return read_telemetry_bag(path, topics=[STREAM_TOPICS[n] for n in names])
