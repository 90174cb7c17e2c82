"""Campaigns: many trials of an experiment, run, resumed, swept and summarised.

Owns the one-trial entry point every executor calls (:mod:`.trial`), the executors (serial, process
pool, Ray: :mod:`.executors`), a run from start or resume to its run-level files (:mod:`.runner`),
sweeps (:mod:`.sweep`), what ``simulate`` does with its options (:mod:`.simulate`), progress lines,
the planner log and MLflow tracking. The files it writes are the run format's (:mod:`sdlrun.rundir`).

May import: ``sdlrun.experiment``, ``sdlrun.tasks`` (the registry, seeds, the effort study),
``sdlrun.rundir``, ``sdlrun.metrics``, ``sdlrun.planning.rrt`` (the planner log's names),
``sdlrun.sim.engines`` (the render probe), ``sdlrun.core``.
Never: ``sdlrun.reporting``, ``sdlrun.cli``, ``sdlrun.api``, ``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""
