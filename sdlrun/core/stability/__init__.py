"""Stability analysis, numpy/scipy only: the sampled admittance loop in contact with a compliant
surface (spectral radius, critical stiffness, margin) and the joint velocity loop.

May import: numpy, scipy, ``sdlrun.choices`` and the rest of ``sdlrun.core``.
"""
