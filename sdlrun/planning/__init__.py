"""Grasp planning: IK (closed form and damped least squares), the planning scene (obstacle boxes and
the collision checks a kit provides: :mod:`.scene`), OMPL RRT* and RRTConnect with restarts, the
virtual wall's bounds, time parameterisation.

May import: ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.sim.protocol`` (the collision checks'
protocol), ompl.
Never: ``sdlrun.tasks``, ``sdlrun.campaign``, ``sdlrun.reporting``, ``sdlrun.experiment``,
``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""
