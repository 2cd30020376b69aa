"""Text tables whose header ends with a ``BEGIN DATA`` line: the PS-set files
(:mod:`sampex_att_ros.io.psset`) and the MDF set tables modelled on them
(:mod:`sampex_att_ros.io.mdf`)."""

from __future__ import annotations

from pathlib import Path

from ..core.errors import IoError

__all__ = ["BEGIN_DATA", "read_table_lines"]

BEGIN_DATA = "BEGIN DATA"


def read_table_lines(path: Path, what: str, error: type[IoError]) -> tuple[list[str], int]:
    """The lines of the ASCII file ``path`` and the index of its ``BEGIN DATA`` line;
    ``error`` naming ``what`` (the kind of file) and ``path`` when either is missing."""
    try:
        lines = path.read_text(encoding="ascii").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{what} {path}: cannot read: {exc}") from exc
    try:
        return lines, lines.index(BEGIN_DATA)
    except ValueError:
        raise error(f"{what} {path}: no line '{BEGIN_DATA}'") from None
