"""Grasp planning: IK (closed form and damped least squares), the collision scene, OMPL RRT* and
RRTConnect with restarts.

May import: ``sdlrun.core``, ``sdlrun.robot``, ``sdlrun.sim`` (the native engine for collision
queries), ompl. Never a task, the campaign or a report.
"""
