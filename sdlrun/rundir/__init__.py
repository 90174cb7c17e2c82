"""The run directory, both ways: layout and atomic writes, the manifest and its locks
(:mod:`.directory`), a trial's files and record (:mod:`.trials`), the run tables (:mod:`.tables`,
:mod:`.summary`, :mod:`.stability`), control-log formats (:mod:`.timeseries`), input paths confined to a
directory; and the typed readers ``report``, ``--resume``, ``export`` and ``import`` use
(:mod:`.readers`, :mod:`.checks`).

May import: ``sdlrun.experiment`` (the resolved config and its settings), ``sdlrun.control.log`` (the
log's columns), ``sdlrun.metrics``, ``sdlrun.core``.
Never: ``sdlrun.tasks``, ``sdlrun.campaign``, ``sdlrun.reporting``, ``sdlrun.recordings``,
``sdlrun.figures``, ``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""
