"""The experiment: what a YAML file says, validated and translated for each layer.

Owns the schema (:mod:`.schema`, pydantic), the bounded YAML front door (:mod:`.yaml_input`), the
loader with located errors (:mod:`.loader`), sensor profiles (:mod:`.profiles`), the generated docs
(:mod:`.docgen`) and the translation of an :class:`~sdlrun.experiment.schema.Experiment` into each
layer's typed settings (:mod:`.settings`, one module per layer).

May import: ``sdlrun.core``, ``sdlrun.choices``, ``sdlrun.errors``; the per-layer settings modules
import their own layer (``settings.sim`` imports ``sdlrun.sim``, and so on) and nothing else.
"""
