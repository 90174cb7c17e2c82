"""Trajectories, numpy only: the min-jerk Cartesian line and time-parameterised joint paths.

May import: numpy, scipy, ``sdlrun.choices`` and the rest of ``sdlrun.core``.
"""
