"""The numpy/scipy-only ground, split by domain. Takes numbers and arrays, never a config, a run
directory or an engine:

- :mod:`.dynamics` — the admittance law (eq10) and its discretisation, the closed-form model, force
  profiles F_ext(t), the wrench at the TCP, the virtual wall, the contact's closed form;
- :mod:`.analysis` — signals and filters, segments, identification of M, B, K, the oscillation
  guard, the interaction metrics of Table II;
- :mod:`.stability` — the sampled loop in contact and the joint loop's spectral radius;
- :mod:`.geometry` — frames and transforms, planar pose from a homography and depth, grasp and
  top-edge geometry;
- :mod:`.motion` — Cartesian and joint trajectories;
- :mod:`.sensors` — the F/T and depth sensor error models;
- at the top: statistics (:mod:`.stats`), detection scores (:mod:`.detection_metrics`), number
  formatting (:mod:`.numbers`) and physical constants (:mod:`.constants`).

May import: numpy, scipy, ``sdlrun.choices`` (enums) and itself; no other library (cv2, pybullet,
mujoco, ompl, pinocchio, pydantic, yaml, pandas, matplotlib: a test holds it, in a fresh interpreter).
Never: ``sdlrun.robot``, ``sdlrun.sim``, ``sdlrun.experiment``.
"""
