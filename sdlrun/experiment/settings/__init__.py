"""The one translation place: a validated :class:`~sdlrun.experiment.schema.Experiment` → the typed
settings of each layer, one module per layer, each importing only its own layer:

* :mod:`.dynamics` — numpy-only settings (``sdlrun.core``): admittance gains, the F/T sensor, force
  pulses, metric thresholds; what ``sdlrun.reporting`` may use;
* :mod:`.control` — the control loop (``sdlrun.control``);
* :mod:`.sim` — the simulated world, gripper and camera (``sdlrun.sim``, ``sdlrun.robot``);
* :mod:`.planning` — IK and the planner (``sdlrun.planning``);
* :mod:`.vision` — the detector (``sdlrun.vision``).

The settings dataclasses carry no defaults of their own: every value comes from the config schema,
by keyword, here. Code that wants the defaults (tests, benchmarks) translates :func:`defaults`, the
experiment with every field at its schema default.

May import: ``sdlrun.experiment``, ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.control``,
``sdlrun.sim.spec``, ``sdlrun.planning``, ``sdlrun.vision`` (each module only its own layer: a test).
Never: ``sdlrun.tasks``, ``sdlrun.campaign``, ``sdlrun.rundir``, ``sdlrun.reporting``,
``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""

from __future__ import annotations

from sdlrun.experiment.schema import Experiment

__all__ = ["defaults"]


def defaults(name: str = "defaults") -> Experiment:
    """The experiment with every field at its schema default (the only name given)."""
    return Experiment(name=name)
