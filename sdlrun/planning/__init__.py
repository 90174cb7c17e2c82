"""Grasp planning: IK, the collision scene, OMPL RRT*, time parameterisation."""
