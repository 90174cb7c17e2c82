"""The experiment: what a YAML file says, validated and translated for each layer.

Owns the schema (:mod:`.schema`, the :class:`~sdlrun.experiment.schema.Experiment`, composed of the
section models of :mod:`.sections`), the loader with located errors (:mod:`.loader`), sensor
profiles (:mod:`.profiles`), the generated docs (:mod:`.docgen`) and the translation of an
experiment into each layer's typed settings (:mod:`.settings`, one module per layer, with rules of
its own). YAML itself is read through :mod:`sdlrun.yaml_input`.

May import: ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.sim.engines`` (the registry's names),
``sdlrun.metrics.docs`` and ``sdlrun.control.log`` (the generated docs).
Never: ``sdlrun.tasks``, ``sdlrun.campaign``, ``sdlrun.rundir``, ``sdlrun.reporting``,
``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""
