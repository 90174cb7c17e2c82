"""The tasks: how a single trial of each task runs and what it records, and the evaluate-vision
commands. :mod:`.hold`, :mod:`.contact` and :mod:`.grasp` (a package of typed stages: setup, look,
targets, plan, monitor, record, outputs, the trial) are the trial tasks, mapped from a config's
``task`` by :mod:`.registry`; :mod:`.effort` is the human-effort study after a run; :mod:`.vision`
holds ``evaluate-vision`` (rendered frames, recorded frames, image pairs); :mod:`.scoring` and
:mod:`.common` are shared.

May import every layer below: ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.sim`` (its registry and
engine-neutral modules, never a kit), ``sdlrun.control``, ``sdlrun.planning``, ``sdlrun.vision``,
``sdlrun.experiment``, ``sdlrun.metrics``, ``sdlrun.rundir``, ``sdlrun.figures``, ``sdlrun.recordings``.
Never: ``sdlrun.campaign``, ``sdlrun.reporting``, ``sdlrun.cli``, ``sdlrun.api``,
``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""
