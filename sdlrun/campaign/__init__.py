"""Campaigns: many trials of an experiment, run, resumed, swept and summarised.

Owns trial seeds and the one-trial entry point every executor calls (:mod:`.trial`), the executors
(serial, process pool, Ray: :mod:`.executors`), a run from start or resume to its run-level files
(:mod:`.runner`), sweeps (:mod:`.sweep`), what ``simulate`` does with its options (:mod:`.simulate`),
progress lines, the planner log, ``summary.csv`` and the console summary, and MLflow tracking.

May import: ``sdlrun.experiment``, ``sdlrun.tasks`` (through the task registry), ``sdlrun.rundir``,
``sdlrun.metrics``, ``sdlrun.core``. Never imported by ``sdlrun.tasks`` or lower layers.
"""
