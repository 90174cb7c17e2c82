"""The robot: UR5e constants (:mod:`.ur5e`), the generated URDF (:mod:`.description`) and its
pinocchio model (:mod:`.model`), shared by control, planning and simulation alike.

Importing this package imports nothing heavy; :mod:`.model` pulls in pinocchio.

May import: ``sdlrun.core``.
Never: ``sdlrun.sim``, ``sdlrun.experiment``.
"""
