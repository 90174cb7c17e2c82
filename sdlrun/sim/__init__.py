"""The simulated world behind one boundary: the :class:`~sdlrun.sim.protocol.WorldLike` protocol
(step, arm state by name, joint torques, the wrist F/T reading, the eye-in-hand RGB-D frame, scene
bodies and contact queries), its PyBullet implementation (:mod:`.world`, :mod:`.bullet_scene`,
:mod:`.camera`, :mod:`.book`, :mod:`.contact_surface`; :mod:`.native` imports PyBullet quietly and
:mod:`.bullet` reads its tuples by name) and its MuJoCo implementation (:mod:`.mujoco_world` and the
``mujoco_*`` modules); :mod:`.engines` picks one. :mod:`.grasp_scene` and :mod:`.distractors` build
the grasp scene through the boundary, for either engine.

May import: ``sdlrun.core``, ``sdlrun.robot``, the engine. Nothing above ``sim/`` imports
``pybullet`` itself.
"""
