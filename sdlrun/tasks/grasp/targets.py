"""Grasp targets from the detected book: candidates, their ranking, the depth refinement.

Rule (docs/grasp.md): the fingers close along the book's detected cover normal made horizontal
(its yaw), the TCP comes straight down (the book stands upright in its holder; a detection that is
not upright was refused as implausible before), ``grasp.depth_m`` below the top edge, the pre-grasp
``grasp.pregrasp_offset_m`` above. The top edge is the detected one, corrected along the cover's up
axis by where the depth image shows it (:func:`~sdlrun.core.geometry.top_edge.top_edge_offset`) when
``grasp.refine_from_depth``, the depth image disagrees by more than REFINE_DEADBAND_M (the two
agree to about a millimetre on a book of the configured size: the measurement's own uncertainty,
docs/grasp.md) and by no more than MAX_REFINE_M (more is not trusted).

Both finger orientations are candidates. A candidate is *reachable* when IK finds the pre-grasp and
the grasp; *clear* when the pre-grasp configuration is collision-free with the planner's margin and
the grasp configuration touches nothing but the book (true-size obstacles: holder, distractors,
table); its *IK margin* is the smallest distance of any joint to its limit over both
configurations. Among clear, reachable candidates: those with a margin ≥ MIN_MARGIN_RAD first, then
the smallest joint-space distance from the current configuration to the pre-grasp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.choices import Outcome
from sdlrun.core.geometry.frames import inverse
from sdlrun.core.geometry.grasp import grasp_candidates
from sdlrun.core.geometry.top_edge import top_edge_offset
from sdlrun.planning.scene import CollisionScene

__all__ = ["GraspTargets", "choose_grasp", "measure_top_edge", "refinement"]

#: a depth correction larger than this is not trusted (m)
MAX_REFINE_M = 0.02
#: a depth offset within ± this is the measurement's own uncertainty: not applied (m)
REFINE_DEADBAND_M = 0.002
#: joints closer than this to a limit rank a candidate after the others (rad)
MIN_MARGIN_RAD = 0.2


@dataclass(frozen=True)
class GraspTargets:
    """Pre-grasp and grasp TCP poses (base frame, from the detection) and their joints."""

    q_pre: np.ndarray  # (6,) rad
    T_pre: np.ndarray  # (4, 4)
    q_grasp: np.ndarray
    T_grasp: np.ndarray
    margin_rad: float  # smallest joint-limit distance over both configurations
    candidates: int  # clear and reachable candidates
    top_offset_m: float  # the depth correction applied to the top edge


class NoGrasp(Exception):
    """No candidate is reachable and clear; ``outcome`` and ``reason`` say which check failed."""

    def __init__(self, outcome: Outcome, reason: str):
        super().__init__(reason)
        self.outcome, self.reason = outcome, reason


def measure_top_edge(frame, T_B_cam: np.ndarray, T_B_cover: np.ndarray, size_m) -> float | None:
    """Where the depth image puts the cover's top edge: m along the cover's up axis from the
    detected one (None: the image does not show it)."""
    return top_edge_offset(frame.depth_m, frame.K, inverse(T_B_cam) @ T_B_cover, size_m)


def refinement(measured_m: float | None) -> float:
    """The correction applied for a measured offset (m): 0 inside the deadband, when not measured or
    when beyond MAX_REFINE_M; the offset otherwise."""
    if measured_m is None or abs(measured_m) <= REFINE_DEADBAND_M or abs(measured_m) > MAX_REFINE_M:
        return 0.0
    return measured_m


def _margin(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    return float(np.min(np.minimum(q - lo, hi - q)))


def choose_grasp(T_B_book: np.ndarray, size_m, *, g, q_now: np.ndarray, up_B: np.ndarray, top_offset_m: float,
                 ik, scene: CollisionScene, lo: np.ndarray, hi: np.ndarray) -> GraspTargets:
    """The ranked choice above. ``ik(T, q_near, what) -> q or raises`` (the trial's IK, which records
    timings). Raises :class:`NoGrasp`."""
    clear, reasons = [], []
    for k, (T_grasp, T_pre) in enumerate(grasp_candidates(T_B_book, size_m, g.depth_m, g.pregrasp_offset_m, up_B,
                                                          top_offset_m)):
        try:
            q_pre = ik(T_pre, q_now, "pre-grasp")
            q_grasp = ik(T_grasp, q_pre, "grasp")
        except NoGrasp as e:
            reasons.append((Outcome.IK_FAILED, f"candidate {k}: {e.reason}"))
            continue
        hits = scene.collisions(q_pre)
        if hits:
            a, b, d = hits[0]
            reasons.append((Outcome.GRASP_FAILED, f"candidate {k}: pre-grasp collides, {a} vs {b}"))
            continue
        with scene.exact():
            hits = [h for h in scene.collisions(q_grasp) if h[1] != "book"]
        if hits:
            a, b, d = hits[0]
            reasons.append((Outcome.GRASP_FAILED, f"candidate {k}: grasp collides, {a} vs {b} ({d * 1e3:.1f} mm)"))
            continue
        margin = min(_margin(q_pre, lo, hi), _margin(q_grasp, lo, hi))
        dist = float(np.linalg.norm(q_pre - q_now))
        clear.append(((margin < MIN_MARGIN_RAD, dist), q_pre, T_pre, q_grasp, T_grasp, margin))
    if not clear:
        outcome = Outcome.GRASP_FAILED if any(o is Outcome.GRASP_FAILED for o, _ in reasons) else Outcome.IK_FAILED
        raise NoGrasp(outcome, "; ".join(r for _, r in reasons) or "no grasp candidate for the detected book")
    clear.sort(key=lambda c: c[0])
    _, q_pre, T_pre, q_grasp, T_grasp, margin = clear[0]
    return GraspTargets(q_pre, T_pre, q_grasp, T_grasp, margin, len(clear), top_offset_m)
