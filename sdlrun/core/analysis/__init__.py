"""Reading logged signals, numpy/scipy only: filters and segments, identification of M, B, K, the
oscillation guard and the interaction metrics of Table II.

May import: numpy, scipy, ``sdlrun.choices`` and the rest of ``sdlrun.core``.
"""
