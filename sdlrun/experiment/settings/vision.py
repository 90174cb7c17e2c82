"""Settings of the detector (``sdlrun.vision``)."""

from __future__ import annotations

from sdlrun.experiment.schema import Experiment
from sdlrun.vision.pairs import PairSettings
from sdlrun.vision.pipeline import DetectorSettings

__all__ = ["detector_settings", "pair_settings"]


def pair_settings(exp: Experiment) -> PairSettings:
    """``vision.pairs`` for ``evaluate-vision --pairs``."""
    p = exp.vision.pairs
    return PairSettings(**{f: getattr(p, f) for f in PairSettings.__dataclass_fields__})


def detector_settings(exp: Experiment) -> DetectorSettings:
    v = exp.vision
    return DetectorSettings(detector=v.detector, matcher=v.matcher, ratio=v.ratio, ransac_reproj_px=v.ransac_reproj_px,
                            min_inliers=v.min_inliers, max_features=v.max_features, pose_method=v.pose_method,
                            image_scale=v.image_scale, fallback_scale=v.fallback_scale)
