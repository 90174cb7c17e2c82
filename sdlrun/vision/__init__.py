"""OpenCV vision: features, matching, homography with gates, planar pose from RGB-D."""
