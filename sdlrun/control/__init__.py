"""The control loop tying the admittance law to the simulated arm: the loop (:mod:`.loop`), its
compiled control-period kernel behind one named call (:mod:`.kernel`), the control log
(:mod:`.log`, the one definition of its fields), references and the loop's protocols.

May import: ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.sim.protocol`` and ``sdlrun.sim.spec`` (the
world through its protocol only).
Never: ``sdlrun.experiment``, ``sdlrun.tasks``, ``sdlrun.planning``, ``sdlrun.sim.bullet``,
``sdlrun.sim.mujoco``.
"""
