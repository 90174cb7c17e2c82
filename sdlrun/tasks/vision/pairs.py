"""``sdlrun evaluate-vision --pairs DIR``: stages 1–3 (features, matching, RANSAC homography + gates)
on real image pairs with a known homography.

``DIR/pairs.csv`` has columns ``template, scene, H`` and optionally ``points`` (paths relative to
DIR). H is a text file with the 3×3 matrix mapping template pixels to scene pixels; ``points`` a
text file with rows ``x_template y_template x_scene y_scene`` (hand-picked correspondences).

* corner error (px) = mean_i ‖Ĥ(c_i) − H(c_i)‖ over the template's four corners c_i,
* transfer error (px) = mean_j ‖Ĥ(p_j) − s_j‖ over the ground-truth correspondences (p_j → s_j):
  the fair measure when a photo pair is planar only in part,

with Ĥ(p) the eq1/eq2 mapping. Every input problem is reported before anything runs, one line each
as ``FILE:LINE: column: message``.
"""

from __future__ import annotations

import csv
import io
import os
import stat
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from sdlrun.core.detection_metrics import PAIR_RECOVERED_PX, pair_error_px
from sdlrun.core.geometry.planar_pose import apply_h
from sdlrun.errors import InputProblems
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.vision import pair_settings
from sdlrun.metrics import METRIC
from sdlrun.rundir.directory import RunDir, write_atomic, write_csv_atomic
from sdlrun.rundir.input_paths import confined_file
from sdlrun.vision.features import Template
from sdlrun.vision.pairs import PairMatcher

__all__ = ["PAIR_COLUMNS", "PairsInputError", "read_pairs", "run_pairs_eval"]

PAIR_COLUMNS = ("pair", "template", "scene", "estimated", "gates", "detected", METRIC.reason.name, "corner_error_px",
                "transfer_error_px", METRIC.inliers.name, "scale", "latency_ms", "template_ms")
class PairsInputError(InputProblems):
    """A pairs directory whose pairs.csv or files cannot be used."""


@dataclass
class Pair:
    template: Path
    scene: Path
    H: np.ndarray  # (3, 3) template px -> scene px
    points: np.ndarray | None  # (n, 4) x_t y_t x_s y_s


#: bounds on what a pairs directory may hold
MAX_PAIRS_CSV_BYTES = 10_000_000
MAX_TEXT_BYTES = 1_000_000  # an H or points file
MAX_ROWS = 10_000
MIN_IMAGE_PX = 16  # an image's short side, at least
MAX_IMAGE_PIXELS = 100_000_000  # as sdlrun.MAX_IMAGE_PIXELS, the bound OpenCV checks the header against


def _read_text(path: Path, limit: int) -> str:
    """A small UTF-8 text file (BOM allowed); ValueError with a message that never quotes its contents."""
    st = path.stat()
    if not stat.S_ISREG(st.st_mode):
        raise ValueError("not a regular file")
    if st.st_size > limit:
        raise ValueError(f"{st.st_size} bytes, more than {limit}")
    raw = path.read_bytes()[: limit + 1]
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ValueError("UTF-16 text: save it as UTF-8")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise ValueError(f"not UTF-8 text (byte {e.start})") from None


def _numbers(path: Path) -> np.ndarray:
    text = _read_text(path, MAX_TEXT_BYTES)
    try:
        rows = [[float(x) for x in line.replace(",", " ").split()] for line in text.splitlines()
                if line.strip() and not line.lstrip().startswith("#")]
    except ValueError:
        raise ValueError("not whitespace-separated numbers") from None
    if not rows or len({len(r) for r in rows}) != 1:
        raise ValueError("rows of unequal length, or no numbers")
    return np.array(rows, dtype=float)


def _matrix(path: Path) -> np.ndarray:
    H = _numbers(path)
    if H.shape != (3, 3) or not np.all(np.isfinite(H)) or abs(np.linalg.det(H)) < 1e-12:
        raise ValueError(f"expected a finite, non-singular 3x3 matrix, got shape {H.shape}")
    return H


def _points(path: Path) -> np.ndarray:
    P = _numbers(path)
    if P.ndim != 2 or P.shape[1] != 4 or len(P) == 0 or not np.all(np.isfinite(P)):
        raise ValueError(f"expected rows of 4 numbers (x_template y_template x_scene y_scene), got {P.shape}")
    return P


def _image_problem(path: Path) -> str | None:
    try:
        img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    except cv2.error:  # OpenCV's header check (sdlrun.MAX_IMAGE_PIXELS) raises in OpenCV 5
        img = None
    if img is None:  # OpenCV refuses an image whose header declares more than the bound (sdlrun.MAX_IMAGE_PIXELS)
        return f"not a readable image, or one whose header declares more than {MAX_IMAGE_PIXELS} pixels"
    h, w = img.shape[:2]
    if min(h, w) < MIN_IMAGE_PX or h * w > MAX_IMAGE_PIXELS:
        return f"{w}x{h} px: outside {MIN_IMAGE_PX} px (short side) .. {MAX_IMAGE_PIXELS} pixels"
    return None


def read_pairs(pairs_dir: Path, allow_absolute: bool = False) -> list[Pair]:
    """Parse and check ``pairs_dir/pairs.csv`` and every file it names (raises PairsInputError).
    Paths are relative to ``pairs_dir`` and must stay inside it unless ``allow_absolute``."""
    root = Path(pairs_dir)
    f = root / "pairs.csv"
    if not f.is_file():
        raise PairsInputError([f"{f}: not found"])
    try:
        text = _read_text(f, MAX_PAIRS_CSV_BYTES)
    except (ValueError, OSError) as e:
        raise PairsInputError([f"{f}: {e}"]) from None
    problems: list[str] = []
    pairs: list[Pair] = []
    try:
        reader = csv.DictReader(io.StringIO(text, newline=""))
        fields = [c.strip() for c in (reader.fieldnames or [])]
        reader.fieldnames = fields
        missing = [c for c in ("template", "scene", "H") if c not in fields]
        if missing:
            raise PairsInputError([f"{f}:1: missing column(s) {', '.join(missing)} (has: {', '.join(fields)[:200]})"])
        for line, row in enumerate(reader, start=2):
            if line - 1 > MAX_ROWS:
                problems.append(f"{f}:{line}: more than {MAX_ROWS} pairs")
                break
            paths: dict[str, Path] = {}
            for col in ("template", "scene", "H", "points"):
                v = (row.get(col) or "").strip()
                if not v:
                    if col != "points":
                        problems.append(f"{f}:{line}: {col}: empty")
                    continue
                p, why = confined_file(root, v, allow_absolute, "the pairs directory")
                if why:
                    problems.append(f"{f}:{line}: {col}: {v[:200]}: {why}")
                else:
                    paths[col] = p
            for col in ("template", "scene"):
                why = _image_problem(paths[col]) if col in paths else None
                if why:
                    problems.append(f"{f}:{line}: {col}: {paths[col]}: {why}")
                    paths.pop(col)
            H = P = None
            for col, fn in (("H", _matrix), ("points", _points)):
                if col in paths:
                    try:
                        val = fn(paths[col])
                    except (ValueError, OSError) as e:
                        problems.append(f"{f}:{line}: {col}: {paths[col]}: {e}")
                        continue
                    H, P = (val, P) if col == "H" else (H, val)
            if H is not None and "template" in paths and "scene" in paths:
                pairs.append(Pair(paths["template"], paths["scene"], H, P))
    except csv.Error as e:
        raise PairsInputError([f"{f}: not a readable CSV ({e})"]) from None
    if problems:
        raise PairsInputError(problems)
    if not pairs:
        raise PairsInputError([f"{f}: no pairs"])
    return pairs


def evaluate_pairs(exp: Experiment, pairs: list[Pair], root: Path, overlay_dir: Path | None = None) -> pd.DataFrame:
    """One row per pair (PAIR_COLUMNS) with the pair matcher of ``vision.pairs``; with ``overlay_dir``
    one overlay per pair (the estimated quad against the true one)."""
    matcher = PairMatcher(pair_settings(exp))
    templates: dict[Path, tuple] = {}  # template features computed once per template
    rows = []
    for i, p in enumerate(pairs):
        corner = transfer = float("nan")
        try:
            if p.template not in templates:
                tpl = Template(cv2.imread(str(p.template), cv2.IMREAD_GRAYSCALE))
                templates[p.template] = (tpl, *matcher.features(tpl.gray))
            tpl, tfeat, _, template_ms = templates[p.template]
            scene = cv2.imread(str(p.scene), cv2.IMREAD_GRAYSCALE)
            sfeat, scale, scene_ms = matcher.features(scene)
            t0 = time.perf_counter()
            src, dst = matcher.match(tfeat, sfeat)
            hres = matcher.estimate(src, dst, tpl.corners_px, (scene.shape[1], scene.shape[0]))
            t = {"scene_features": scene_ms, "match_estimate": 1e3 * (time.perf_counter() - t0)}
        except cv2.error as e:  # recorded, and the other pairs go on
            msg = str(e).strip().splitlines()[-1][:200] if str(e).strip() else "cv2.error"
            rows.append({"pair": i, "template": os.path.relpath(p.template, root.resolve()),
                         "scene": os.path.relpath(p.scene, root.resolve()), "estimated": False,
                         "gates": f"opencv error: {msg}", "detected": False, METRIC.reason.name: f"opencv error: {msg}",
                         "corner_error_px": corner, "transfer_error_px": transfer, METRIC.inliers.name: 0,
                         "scale": float("nan"), "latency_ms": float("nan"), "template_ms": float("nan")})
            continue
        if hres.estimated:  # the estimator is scored whatever the gates said
            c = tpl.corners_px
            corner = float(np.linalg.norm(apply_h(hres.H, c) - apply_h(p.H, c), axis=1).mean())
            if p.points is not None:
                transfer = float(np.linalg.norm(apply_h(hres.H, p.points[:, :2]) - p.points[:, 2:], axis=1).mean())
        rows.append({"pair": i, "template": os.path.relpath(p.template, root.resolve()),
                     "scene": os.path.relpath(p.scene, root.resolve()), "estimated": hres.estimated,
                     "gates": hres.reason if hres.estimated else "n/a", "detected": hres.ok,
                     METRIC.reason.name: hres.reason,
                     "corner_error_px": corner, "transfer_error_px": transfer, METRIC.inliers.name: hres.inliers,
                     "scale": scale, "latency_ms": sum(t.values()), "template_ms": template_ms})
        if overlay_dir is not None:
            from sdlrun.vision.overlay import pair_overlay

            estimated = None if hres.H is None else apply_h(hres.H, tpl.corners_px)
            png = pair_overlay(scene, apply_h(p.H, tpl.corners_px), estimated, f"pair {i}: {rows[-1]['reason']}")
            write_atomic(overlay_dir / f"pair_{i:03d}.png", png)
    return pd.DataFrame(rows, columns=list(PAIR_COLUMNS))




def summarise_pairs(df: pd.DataFrame) -> pd.DataFrame:
    """pairs, estimated, passing the gates, recovered (error ≤ PAIR_RECOVERED_PX), median errors over the
    estimated pairs, median latency."""
    e = df[df.estimated.astype(bool)]
    err = pair_error_px(e.transfer_error_px, e.corner_error_px)
    return pd.DataFrame([{"pairs": len(df), "estimated": len(e), "passed_gates": int(df.detected.astype(bool).sum()),
                          "recovered_5px": int((err <= PAIR_RECOVERED_PX).sum()),
                          "corner_error_px_median": e.corner_error_px.median(),
                          "transfer_error_px_median": e.transfer_error_px.median(),
                          "latency_ms_median": df.latency_ms.median()}])


def run_pairs_eval(exp: Experiment, pairs_dir: Path, out: Path, allow_absolute: bool = False
                   ) -> tuple[Path, pd.DataFrame]:
    pairs = read_pairs(pairs_dir, allow_absolute)  # everything checked before the run directory exists
    run = RunDir(out, exp)
    table = evaluate_pairs(exp, pairs, Path(pairs_dir), run.path / "overlays")
    write_csv_atomic(run.path / "pairs.csv", table)
    summary = summarise_pairs(table)
    write_csv_atomic(run.path / "pairs_summary.csv", summary)
    run.write_manifest(complete=True, extra={"pairs_dir": str(pairs_dir), "pairs": len(pairs)})
    return run.path, summary
