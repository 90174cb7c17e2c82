"""OpenCV vision: features, matching, homography with gates, planar pose from RGB-D, overlays, and
recorded RGB-D frames in and out. Takes arrays and paths, never a config.

May import: ``sdlrun.core``, OpenCV, ``sdlrun.rundir.directory`` and ``sdlrun.rundir.input_paths``
(writing and confining files).
Never: ``sdlrun.tasks``, ``sdlrun.campaign``, ``sdlrun.reporting``, ``sdlrun.sim.bullet``,
``sdlrun.sim.mujoco``.
"""
