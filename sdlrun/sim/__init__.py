"""The simulated world behind one boundary, and the engines that implement it.

Engine-neutral: the protocols (:mod:`.protocol`: ``WorldLike``, ``VisionSceneLike``,
``CollisionSceneLike``), the specs and types every engine builds from or returns (:mod:`.spec`: world,
arm reading, camera, light, frame, surface, the vision scene's layout), the cover texture
(:mod:`.cover`), the workcell (:mod:`.workcell`), the grasp scene and distractors built through the
boundary (:mod:`.grasp_scene`, :mod:`.distractors`), and the registry (:mod:`.engines`) that maps
``sim.engine`` and ``camera.renderer`` to a kit. The kits: :mod:`.bullet` (PyBullet) and
:mod:`.mujoco` (MuJoCo); each is the only importer of its engine, and kits never import each other.

Nothing outside ``sim/`` imports an engine or names one; the kits have rules of their own.

May import: ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.cache``.
Never: ``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco`` (the registry imports a kit by its name, at run time).
"""
