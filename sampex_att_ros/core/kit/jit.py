"""The one place the attitude kit's per-sample loops are compiled (numba).

:func:`compiled` is ``numba.njit`` with the kit's options: no Python objects in the compiled
code (nopython), Python's error model (a float division by zero raises ZeroDivisionError,
as the same source does as plain Python, so callers catch the same ArithmeticError either
way), no fast-math (IEEE arithmetic in source order: the compiled and the interpreted runs
of one function give equal results), and ``cache=True``: the machine code is written beside
the module's source (its ``__pycache__``, inside the virtual environment for an installed
package) on the first call and loaded from there by every later process, so only the first
run after an install pays the compilation (``tools/setup.sh`` pays it at set-up).

With the environment variable ``NUMBA_DISABLE_JIT=1`` numba returns the functions
unchanged: the same source runs as plain Python (``test/test_kit_compiled.py`` checks that
both give the same outputs).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

__all__ = ["compiled"]

F = TypeVar("F", bound=Callable[..., Any])


def compiled(fn: F) -> F:
    """``fn`` compiled in nopython mode with an on-disk cache (module doc); ``fn`` itself
    under ``NUMBA_DISABLE_JIT=1``."""
    return cast(F, numba.njit(cache=True, nogil=True, error_model="python", fastmath=False)(fn))
