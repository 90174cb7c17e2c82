"""Make a harder image-pair set for ``bench_vision.py --pairs``: real photographs (scikit-image's,
public domain) seen through known homographies of four kinds — partial overlap, zoom, in-plane
rotation, wide baseline (a steep tilt) — pasted onto another photograph, with noise and JPEG. The
geometry is synthetic (the photographs are real), so the corner and transfer errors are exact. (The
real Middlebury stereo pair is in tests/test_vision_pairs.py.)

    .venv/bin/python benchmarks/make_pairs.py OUT_DIR
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import cv2
import numpy as np
from skimage import data as skdata

SCENE_WH = (800, 600)


def plane_H(tilt_deg: float, roll_deg: float, scale: float, shift_px=(0.0, 0.0), tpl_wh=(512, 512)) -> np.ndarray:
    w, h = tpl_wh
    a, r = math.radians(tilt_deg), math.radians(roll_deg)
    f = 700.0
    K = np.array([[f, 0, SCENE_WH[0] / 2 + shift_px[0]], [0, f, SCENE_WH[1] / 2 + shift_px[1]], [0, 0, 1]])
    Ry = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    Rz = np.array([[math.cos(r), -math.sin(r), 0], [math.sin(r), math.cos(r), 0], [0, 0, 1]])
    R = Rz @ Ry
    s = 0.4 * scale / w
    A = np.array([[s, 0, -w / 2 * s], [0, s, -h / 2 * s], [0, 0, 1]])
    return K @ np.column_stack([R[:, 0], R[:, 1], [0, 0, 1.0]]) @ A


def main() -> None:
    if len(sys.argv) != 2 or sys.argv[1].startswith("-"):  # never a directory named "--help"
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        raise SystemExit(0 if len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help") else 2)
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    photos = {n: cv2.resize(getattr(skdata, n)(), (512, 512), interpolation=cv2.INTER_AREA)
              for n in ("astronaut", "coffee", "chelsea", "rocket")}
    bg = cv2.resize(skdata.immunohistochemistry(), SCENE_WH)
    kinds = {"partial": dict(tilt_deg=15, roll_deg=5, scale=1.6, shift_px=(330, 120)),
             "zoom": dict(tilt_deg=10, roll_deg=0, scale=3.0),
             "rotation": dict(tilt_deg=10, roll_deg=60, scale=1.0),
             "wide": dict(tilt_deg=62, roll_deg=0, scale=1.0)}
    rows = ["template,scene,H,points"]
    for name, img in photos.items():
        cv2.imwrite(str(out / f"{name}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
        for kind, kw in kinds.items():
            H = plane_H(**kw)
            warped = cv2.warpPerspective(img, H, SCENE_WH)
            mask = cv2.warpPerspective(np.full(img.shape[:2], 255, np.uint8), H, SCENE_WH) > 0
            scene = bg.copy()
            scene[mask] = warped[mask]
            scene = np.clip(scene + rng.normal(0, 4, scene.shape), 0, 255).astype(np.uint8)
            stem = f"{name}_{kind}"
            cv2.imwrite(str(out / f"{stem}.jpg"), cv2.cvtColor(scene, cv2.COLOR_RGB2BGR),
                        [cv2.IMWRITE_JPEG_QUALITY, 85])
            np.savetxt(out / f"{stem}_H.txt", H)
            p = rng.uniform(20, 490, (30, 2))
            q = np.column_stack([p, np.ones(len(p))]) @ H.T
            q = q[:, :2] / q[:, 2:]
            keep = (q[:, 0] >= 0) & (q[:, 0] < SCENE_WH[0]) & (q[:, 1] >= 0) & (q[:, 1] < SCENE_WH[1])
            np.savetxt(out / f"{stem}_pts.txt", np.column_stack([p[keep], q[keep]]))
            rows.append(f"{name}.png,{stem}.jpg,{stem}_H.txt,{stem}_pts.txt")
    (out / "pairs.csv").write_text("\n".join(rows) + "\n")
    print(f"{len(rows) - 1} pairs in {out}")


if __name__ == "__main__":
    main()
