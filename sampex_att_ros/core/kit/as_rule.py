"""The onboard ACS's AS-set rule (seed 000 sections 3 and 6) as a compiled loop.

An attitude solution becomes an AS set (is telemetered) when, since the last AS set, the
attitude has turned by at least the threshold (nonspin mode: ``2 acos |q . q_last| >= th``,
taken as ``|q . q_last| <= cos(th / 2)``) or, in spin mode, the spin interval has passed
(``(t - t_last) + dt > interval``, ``dt`` the sample's own spacing).  Each decision depends on
the last AS set, so the rule is sequential: one pass over the solutions, compiled
(:func:`.jit.compiled`).  The dot product is taken element by element in index order, so
the decisions do not depend on how the stream is chunked.
"""

from __future__ import annotations

import numpy as np

from sampex_att_ros.core.arrays import BoolArray, FloatArray
from sampex_att_ros.core.kit.jit import compiled

__all__ = ["as_set_rule"]


@compiled
def as_set_rule(
    t_s: FloatArray, q_gei_body: FloatArray, dt_s: FloatArray, spin: BoolArray, cos_half_threshold: float,
    spin_interval_s: float, last_t_s: float, last_q: FloatArray, fired: BoolArray,
) -> int:
    """Mark in ``fired`` (m,) the solutions that are AS sets; the index of the last one (-1: none).

    ``t_s`` (m,) solution times (s), ``q_gei_body`` (m, 4), ``dt_s`` (m,) each solution's
    spacing from the sample before it (s, 0 where unknown), ``spin`` (m,) the spin state per
    solution; ``cos_half_threshold`` = cos(threshold / 2) of the nonspin rule,
    ``spin_interval_s`` the spin rule's interval; ``last_t_s`` and ``last_q`` (4,) the last AS
    set before these solutions (``last_q`` NaN: none, then the first solution is one).
    """
    m = t_s.shape[0]
    last = -1
    k0 = 0
    lt = last_t_s
    a0, a1, a2, a3 = last_q[0], last_q[1], last_q[2], last_q[3]
    if m and a0 != a0:  # NaN: no AS set yet
        fired[0] = True
        last = 0
        lt = t_s[0]
        a0, a1, a2, a3 = q_gei_body[0, 0], q_gei_body[0, 1], q_gei_body[0, 2], q_gei_body[0, 3]
        k0 = 1
    for k in range(k0, m):
        if spin[k]:
            hit = (t_s[k] - lt) + dt_s[k] > spin_interval_s
        else:
            d = np.abs(q_gei_body[k, 0] * a0 + q_gei_body[k, 1] * a1 + q_gei_body[k, 2] * a2
                       + q_gei_body[k, 3] * a3)
            hit = d <= cos_half_threshold  # rotation angle 2 acos|d| >= threshold
        if hit:
            fired[k] = True
            last = k
            lt = t_s[k]
            a0, a1, a2, a3 = q_gei_body[k, 0], q_gei_body[k, 1], q_gei_body[k, 2], q_gei_body[k, 3]
    return last
