"""Errors of a stereo depth camera on an ideal z-depth image. numpy only.

For an active stereo camera of baseline B (m) and focal length f (px) the disparity is
d = f B / z, so an RMS disparity error s (px, the "subpixel") gives the RMS depth error

    σ_z(z) = z² · s / (f · B)                                                (grows as z²)

and each valid pixel gets z + σ_z(z) · ε, ε ~ N(0, 1). A pixel has no depth (NaN) when it is
nearer than the minimum range z_min, within ``edge_invalid_px`` of a depth discontinuity (a
neighbour differing by more than ``edge_jump_m``: occlusion shadows and flying pixels), or on an
IR-dark (grey < ``dark_threshold``) or specular (grey > ``specular_threshold``) patch of the image.
Figures and sources: docs/sensors.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DepthSensorSpec", "degrade_depth", "depth_rms_m"]


@dataclass(frozen=True)
class DepthSensorSpec:
    """A depth camera's error model (from ``camera.depth`` by sdlrun.experiment.settings)."""

    baseline_m: float  # 0: no depth noise
    subpixel: float  # RMS disparity error, px
    focal_px: float  # of the depth imager
    min_z_m: float
    edge_invalid_px: int
    edge_jump_m: float
    dark_threshold: int  # grey level, 0..256 (0: none)
    specular_threshold: int  # grey level, 0..256 (256: none)

    @property
    def ideal(self) -> bool:
        return not (self.baseline_m > 0 and self.subpixel > 0) and self.min_z_m <= 0 and self.edge_invalid_px == 0 \
            and self.dark_threshold <= 0 and self.specular_threshold >= 256


def depth_rms_m(z_m, spec: DepthSensorSpec):
    """σ_z = z² · subpixel / (focal_px · baseline_m) (m); zero when the baseline or subpixel is 0."""
    if not (spec.baseline_m > 0 and spec.subpixel > 0):
        return np.zeros_like(np.asarray(z_m, float))
    return np.asarray(z_m, float) ** 2 * spec.subpixel / (spec.focal_px * spec.baseline_m)


def _dilate(mask: np.ndarray, r: int) -> np.ndarray:
    """Grow a boolean mask by r pixels (a (2r+1)² square), without SciPy's image module."""
    if r <= 0 or not mask.any():
        return mask
    out = mask.copy()
    h, w = mask.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            ys, yd = (slice(max(dy, 0), h + min(dy, 0)), slice(max(-dy, 0), h + min(-dy, 0)))
            xs, xd = (slice(max(dx, 0), w + min(dx, 0)), slice(max(-dx, 0), w + min(-dx, 0)))
            out[yd, xd] |= mask[ys, xs]
    return out


def degrade_depth(depth_m: np.ndarray, gray: np.ndarray, spec: DepthSensorSpec, rng: np.random.Generator
                  ) -> np.ndarray:
    """The depth image (H, W) a camera with ``spec`` would report for the ideal ``depth_m`` (NaN: no
    depth) and the grey image ``gray`` (H, W) uint8 of the same view."""
    z = np.asarray(depth_m, float)
    out = z + depth_rms_m(np.nan_to_num(z), spec) * rng.standard_normal(z.shape)
    bad = ~np.isfinite(z)
    if spec.min_z_m > 0:
        bad |= z < spec.min_z_m
    if spec.edge_invalid_px > 0:
        zf = np.where(np.isfinite(z), z, 1e3)
        jump = np.zeros_like(bad)
        jx = np.abs(np.diff(zf, axis=1)) > spec.edge_jump_m  # both pixels either side of a jump
        jy = np.abs(np.diff(zf, axis=0)) > spec.edge_jump_m
        jump[:, 1:] |= jx
        jump[:, :-1] |= jx
        jump[1:, :] |= jy
        jump[:-1, :] |= jy
        bad |= _dilate(jump, spec.edge_invalid_px)
    g = np.asarray(gray)
    if spec.dark_threshold > 0:
        bad |= g < spec.dark_threshold
    if spec.specular_threshold < 256:
        bad |= g > spec.specular_threshold
    out[bad] = np.nan
    return out
