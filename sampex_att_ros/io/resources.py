"""Where the shipped data files are: ``config/`` of the source tree or of an install.

A source checkout has them at ``<repo>/config``; an install (pip or colcon) at
``<prefix>/share/sampex_att_ros/config`` (setup.py's data_files).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["config_path"]


def config_path(*parts: str) -> Path:
    """``config/<parts...>`` of the source tree, else of the installed share directory.

    The first candidate that exists wins; when none does, the source-tree path is
    returned, so an error about it names the file that was expected.
    """
    here = Path(__file__).resolve()
    candidates = [here.parents[2] / "config" / Path(*parts)]
    candidates += [p / "share" / "sampex_att_ros" / "config" / Path(*parts) for p in here.parents]
    for c in candidates:
        if c.exists():
            return c
    return candidates[0]
