"""The MuJoCo kit: the world (:mod:`.world`, its scene bodies :mod:`.scene` and :mod:`.bodies`, the
compliant surface :mod:`.surface`, the ideal-mode servo :mod:`.servo`), frames rendered through EGL
(:mod:`.camera`), the evaluate-vision scene (:mod:`.vision`); :mod:`.importer` imports MuJoCo with
its OpenGL platform chosen first and probes rendering in a child. :mod:`.kit` is what the registry
(:mod:`sdlrun.sim.engines`) loads.

May import: ``mujoco`` (only this package does), ``sdlrun.sim`` (the engine-neutral modules, never
another kit), ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.cache``, ``sdlrun.choices``.
Never: ``sdlrun.sim.bullet``.
"""
