"""Figures: per-trial plots (force, displacement, 3-D path) and the shared plot style.

May import: matplotlib, numpy, ``sdlrun.control.log`` (phases), ``sdlrun.rundir.directory`` (atomic
writes).
Never: ``sdlrun.tasks``, ``sdlrun.campaign``, ``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""
