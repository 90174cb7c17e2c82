"""OpenCV vision: features, matching, homography with gates, planar pose from RGB-D, overlays, and
recorded RGB-D frames in and out.

May import: ``sdlrun.core``, OpenCV. Never a simulator.
"""
