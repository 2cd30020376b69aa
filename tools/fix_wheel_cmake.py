"""Rewrite the build-image include paths that the ROS wheels export in CMake files.

The ros-jazzy-* wheels were built in a manylinux image; about twenty exported
``*.cmake`` files under ``$VIRTUAL_ENV/share`` name that image's Python and numpy
include directories, and CMake's generate step fails on them.  This replaces them
with this interpreter's include directory and ``numpy.get_include()``.
Idempotent: a second run changes nothing.
"""

from __future__ import annotations

import re
import sys
import sysconfig
from pathlib import Path

import numpy

PY_INCLUDE = re.compile(r"/opt/python/cp3\d+-cp3\d+/include/python3\.\d+")
NP_INCLUDE = re.compile(r"/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/_core/include")


def main() -> int:
    prefix = Path(sys.prefix)
    py_inc = sysconfig.get_paths()["include"]
    np_inc = numpy.get_include()
    changed = 0
    for path in (prefix / "share").rglob("*.cmake"):
        text = path.read_text(encoding="utf-8", errors="surrogateescape")
        new = PY_INCLUDE.sub(py_inc, NP_INCLUDE.sub(np_inc, text))
        if new != text:
            path.write_text(new, encoding="utf-8", errors="surrogateescape")
            changed += 1
    print(f"fix_wheel_cmake: {changed} CMake file(s) rewritten under {prefix / 'share'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
