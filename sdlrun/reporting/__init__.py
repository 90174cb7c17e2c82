"""``sdlrun report``: Table I / Table II, paper vs physics, figures, summary.csv from run directories.

Reads written files only, through the run format's typed readers (:mod:`sdlrun.rundir.readers`).

May import: ``sdlrun.core``, ``sdlrun.metrics``, ``sdlrun.experiment``, ``sdlrun.rundir``,
``sdlrun.figures``, ``sdlrun.control.log``, ``sdlrun.tasks.scoring``, ``sdlrun.tasks.registry`` and
``sdlrun.tasks.effort.baselines`` (names), ``sdlrun.sim.engines`` (the registry's names).
Never: ``sdlrun.campaign``, ``sdlrun.planning``, ``sdlrun.vision``, ``sdlrun.sim.bullet``,
``sdlrun.sim.mujoco``.
"""
