"""Figures: per-trial plots (force, displacement, 3-D path) and the shared plot style.

May import: matplotlib, numpy, ``sdlrun.control.log`` (phases). Never a simulator or a task.
"""
