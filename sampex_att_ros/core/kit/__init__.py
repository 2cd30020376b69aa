"""The attitude kit: quaternion algebra, TRIAD and Wahba solvers in plain floats.

Per-sample functions take and return tuples of floats (no Python objects, no scipy), so
they can be compiled as they are; the stack functions loop over them.
"""
