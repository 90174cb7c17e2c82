"""Frames and geometry, numpy only: rotations and transforms (``T_a_b``: frame b in frame a),
the planar pose from a homography and depth (eq6), the grasp and top-edge geometry of the book.

May import: numpy, scipy, ``sdlrun.choices`` and the rest of ``sdlrun.core``.
"""
