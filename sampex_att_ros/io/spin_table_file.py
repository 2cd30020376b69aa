"""Read seed 000 Table A1 (``config/spin_table_a1.yaml``) into a core :class:`SpinTable`."""

from __future__ import annotations

from pathlib import Path

import yaml  # type: ignore[import-untyped]

from ..core.errors import CoreError
from ..core.ground.spin_rates import SpinTable, spin_table_from_rows
from .resources import config_path

__all__ = ["DEFAULT_SPIN_TABLE", "load_spin_table"]

#: The shipped table (every row of seed 000 Table A1).
DEFAULT_SPIN_TABLE = ("spin_table_a1.yaml",)


def load_spin_table(path: Path | str | None = None) -> SpinTable:
    """The table in ``path`` (default: the shipped one); errors name the file (CoreError)."""
    file = config_path(*DEFAULT_SPIN_TABLE) if path is None else Path(path)
    try:
        data = yaml.safe_load(file.read_text())
    except OSError as exc:
        raise CoreError(f"spin table {file}: cannot read: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise CoreError(f"spin table {file}: invalid YAML: {str(exc).splitlines()[0]}") from None
    rows = data.get("rows") if isinstance(data, dict) else None
    if not isinstance(rows, list):
        raise CoreError(f"spin table {file}: no 'rows:' list")
    return spin_table_from_rows(rows, source=f"spin table {file}")
