"""The sections of an experiment config, one module per layer (mirroring :mod:`sdlrun.experiment.settings`):
:mod:`.base` (building blocks), :mod:`.files` (file checks), :mod:`.run`, :mod:`.sim`, :mod:`.vision`,
:mod:`.planning`, :mod:`.control`, :mod:`.dynamics`; :mod:`.physics` holds the physics checks across
sections. :class:`sdlrun.experiment.schema.Experiment` composes them.

May import: pydantic, ``sdlrun.choices``, ``sdlrun.core``, ``sdlrun.robot`` (constants),
``sdlrun.experiment.profiles``, ``sdlrun.sim.engines`` (the registry's names; no engine); ``files``
also OpenCV.
"""
