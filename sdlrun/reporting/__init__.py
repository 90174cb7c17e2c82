"""``sdlrun report``: Table I / Table II, paper vs physics, figures, summary.csv from run directories.

Reads written files only. May import: ``sdlrun.core``, ``sdlrun.metrics``, ``sdlrun.experiment``
(schema, loader, ``settings.dynamics``), ``sdlrun.rundir``, ``sdlrun.figures``, ``sdlrun.control.log``
and ``sdlrun.tasks.scoring``/``registry``; never a simulator, a planner or the vision pipeline
(a test walks the import graph).
"""
