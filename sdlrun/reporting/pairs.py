"""The report's section for ``evaluate-vision --pairs`` runs: the summary, one row per pair (its
error, inliers, latency and the failure reason) and the overlays of the estimated against the true
quad (the failures first)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sdlrun.core.detection_metrics import PAIR_RECOVERED_PX, pair_error_px
from sdlrun.core.numbers import fmt

__all__ = ["PAIR_OVERLAYS", "pair_figures", "pairs_lines"]

#: overlays per pairs run in the report
PAIR_OVERLAYS = 6


def _error(run) -> np.ndarray:
    t = run.pairs
    return pair_error_px(t.transfer_error_px, t.corner_error_px)


def pairs_lines(runs) -> list[str]:
    out = []
    for run in runs:
        t, p = run.pairs, run.exp.vision.pairs
        err = _error(run)
        est = t.estimated.astype(bool)
        rec = int((err <= PAIR_RECOVERED_PX).sum())
        det = str(p.detector) + (f" (max tilt {p.asift_max_tilt})" if p.detector == "asift" else "")
        out += [f"## Image pairs ({run.exp.name})", "",
                f"{len(t)} pairs from `{run.manifest.get('pairs_dir', '?')}`: {int(est.sum())} estimated, "
                f"{int(t.detected.astype(bool).sum())} passing the gates, **{rec}/{len(t)} recovered** within "
                f"{PAIR_RECOVERED_PX:g} px (transfer error over the given correspondences, else the corner error); "
                f"median latency {fmt(float(t.latency_ms.median()))} ms per pair (scene features, matching, estimate). "
                f"Settings: {det}, ratio {p.ratio:g} ({p.ratio_test}), {p.estimator} at {p.reproj_px:g} px, "
                f"{p.refine_rounds} refits, RootSIFT {'on' if p.root_sift else 'off'} (docs/vision.md).", "",
                "| Pair | Scene | Error (px) | Inliers | Latency (ms) | Result |", "|---|---|---|---|---|---|"]
        for (_, r), e in zip(t.iterrows(), err, strict=True):
            result = "recovered" if e <= PAIR_RECOVERED_PX else (f"off by {fmt(e)} px ({r.reason})" if r.estimated
                                                           else str(r.reason))
            out.append(f"| {int(r.pair)} | {Path(str(r.scene)).name} | {fmt(e)} | {int(r.inliers)} | "
                       f"{fmt(float(r.latency_ms))} | {result} |")
        out.append("")
    return out


def pair_figures(runs) -> list[tuple[str, str, Path]]:
    """(file name, caption, overlay path): per run, the failed pairs first, then the recovered ones."""
    figs = []
    for i, run in enumerate(runs):
        err = _error(run)
        order = sorted(range(len(err)), key=lambda k: (err[k] <= PAIR_RECOVERED_PX, k))
        for k in order[:PAIR_OVERLAYS]:
            f = run.overlay(int(run.pairs.pair.iloc[k]))
            if f is not None:
                state = "recovered" if err[k] <= PAIR_RECOVERED_PX else "not recovered"
                figs.append((f"pairs{i}_pair{k:03d}.png", f"{run.exp.name}: pair {k} ({state}): estimated quad "
                             "(orange) and the true one (green)", f))
    return figs
