"""The rosbags type store of this project: ROS 2 Jazzy types plus sampex_att_msgs.

The custom message definitions are read from ``msg_defs/msg/*.msg`` of a source
checkout, else from ``<prefix>/share/sampex_att_msgs/msg`` of an install
(AMENT_PREFIX_PATH first, then this interpreter's prefix).
"""

from __future__ import annotations

import os
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from ..core.errors import MessageDefinitionError

__all__ = ["CUSTOM_PACKAGE", "custom_msg_dir", "project_typestore"]

CUSTOM_PACKAGE = "sampex_att_msgs"


def _candidate_dirs() -> list[Path]:
    here = Path(__file__).resolve().parents[2] / "msg_defs" / "msg"
    dirs = [here]
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            dirs.append(Path(prefix) / "share" / CUSTOM_PACKAGE / "msg")
    dirs.append(Path(sys.prefix) / "share" / CUSTOM_PACKAGE / "msg")
    return dirs


def custom_msg_dir() -> Path:
    """Directory holding the ``.msg`` files of sampex_att_msgs."""
    for d in _candidate_dirs():
        if d.is_dir() and any(d.glob("*.msg")):
            return d
    tried = ", ".join(str(d) for d in _candidate_dirs())
    raise MessageDefinitionError(f"no {CUSTOM_PACKAGE} message definitions found (looked in {tried})")


@lru_cache(maxsize=1)
def project_typestore() -> Typestore:
    """A Jazzy type store with every sampex_att_msgs type registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    for path in sorted(custom_msg_dir().glob("*.msg")):
        name = f"{CUSTOM_PACKAGE}/msg/{path.stem}"
        try:
            types.update(get_types_from_msg(path.read_text(encoding="utf-8"), name))
        except Exception as exc:  # rosbags raises several parser errors
            raise MessageDefinitionError(f"{path}: cannot parse message definition: {exc}") from exc
    store.register(types)
    return store
