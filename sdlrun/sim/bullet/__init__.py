"""The PyBullet kit: the world (:mod:`.world`, its scene bodies :mod:`.scene`, the book :mod:`.book`,
the compliant surface :mod:`.surface`), TinyRenderer frames (:mod:`.camera`), the evaluate-vision
scene (:mod:`.vision`), the planning scene's collision checks (:mod:`.planning_scene`); :mod:`.native`
imports PyBullet quietly and :mod:`.tuples` reads its tuples by name. :mod:`.kit` is what the
registry (:mod:`sdlrun.sim.engines`) loads.

May import: ``pybullet`` (only this package does), ``sdlrun.sim`` (the engine-neutral modules, never
another kit), ``sdlrun.planning.scene`` (the obstacle boxes), ``sdlrun.core``, ``sdlrun.robot``,
``sdlrun.cache``, ``sdlrun.choices``.
Never: ``sdlrun.sim.mujoco``.
"""
