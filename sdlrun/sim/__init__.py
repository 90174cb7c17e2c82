"""The simulated world behind one boundary: the :class:`~sdlrun.sim.protocol.WorldLike` protocol
(step, arm state by name, joint torques, the wrist F/T reading, the eye-in-hand RGB-D frame, scene
bodies and contact queries) and its PyBullet implementation (:mod:`.world`, :mod:`.camera`,
:mod:`.book`, :mod:`.grasp_scene`, :mod:`.distractors`; :mod:`.native` imports PyBullet quietly and
:mod:`.bullet` reads its tuples by name).

May import: ``sdlrun.core``, ``sdlrun.robot``, the engine. Nothing above ``sim/`` imports
``pybullet`` itself.
"""
