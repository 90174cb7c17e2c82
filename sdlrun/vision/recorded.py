"""Recorded RGB-D frames on disk: the format ``evaluate-vision --recorded DIR`` reads and
``--save-frames DIR`` writes (so the two round-trip).

Layout::

    DIR/camera_info.yaml   intrinsics, ROS CameraInfo-compatible (see below)
    DIR/frames.csv         frame, color, depth[, present][, x_m, y_m, z_m, qw, qx, qy, qz]
    DIR/<color>            colour image (PNG or JPEG), a path inside DIR (others: --allow-absolute-paths)
    DIR/<depth>            aligned depth: 16-bit PNG (units × depth_scale = metres) or .npy (metres)

``camera_info.yaml`` is the ``camera_calibration`` file ROS writes (``image_width``,
``image_height``, ``camera_matrix: {rows: 3, cols: 3, data: [9]}``, ``distortion_model``,
``distortion_coefficients: {data: [...]}``) or the fields of a ``sensor_msgs/CameraInfo`` message
(``width``, ``height``, ``K`` [9], ``D``); plus ``depth_scale`` (metres per 16-bit depth unit,
default 0.001, i.e. millimetres as a RealSense writes them). With non-zero distortion the colour
image is undistorted (bilinear) and the depth (nearest, so no depth is invented at edges).

``frames.csv``: ``present`` (1/0, default 1) says whether the cover is in view; the ground-truth
cover pose in the camera frame (``x_m, y_m, z_m`` and a unit quaternion ``qw, qx, qy, qz``; cover
frame: origin at its centre, i across, j up, k out of the cover) is optional: without it a frame is
scored for detection and timing only. Depth 0 (PNG) or NaN (npy) is no depth.

Recording one from a RealSense (``pyrealsense2``, optional; this reader does not need it): align
depth to colour (``rs.align(rs.stream.color)``), save ``color/NNNNNN.png`` and the raw
``depth/NNNNNN.png`` (uint16), and write the colour stream's intrinsics (fx, fy, ppx, ppy, coeffs)
and ``depth_scale = depth_sensor.get_depth_scale()`` to ``camera_info.yaml``.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from sdlrun.core.geometry.frames import quat_to_matrix, transform
from sdlrun.core.geometry.planar_pose import quaternion_wxyz
from sdlrun.errors import InputProblems
from sdlrun.rundir.directory import write_atomic
from sdlrun.rundir.input_paths import confined_file
from sdlrun.yaml_input import YamlInputError, compose_and_load, read_text_file

__all__ = ["RecordedFrame", "RecordedInputError", "RecordedSet", "index_recorded", "read_recorded", "write_recorded"]

GT_COLUMNS = ("x_m", "y_m", "z_m", "qw", "qx", "qy", "qz")
MAX_FRAMES = 100_000
MAX_SIDE_PX = 16_384  # image_width, image_height


class RecordedInputError(InputProblems):
    """A recorded-frames directory that cannot be read (one line per problem, naming the file)."""


@dataclass
class RecordedFrame:
    frame: int
    rgb: np.ndarray  # (H, W, 3) uint8
    depth_m: np.ndarray  # (H, W) float, NaN: no depth
    K: np.ndarray  # (3, 3)
    present: bool
    T_cam_cover: np.ndarray | None  # (4, 4) ground truth, or None


def _intrinsics(f: Path) -> tuple[np.ndarray, np.ndarray, int, int, float]:
    """(K, D, width, height, depth_scale) from a CameraInfo-style YAML; ValueError when malformed."""
    try:
        _, d = compose_and_load(read_text_file(f))
    except YamlInputError as e:
        raise ValueError(f"line {e.line}: {e.message}" if e.line else e.message) from None
    if not isinstance(d, dict):
        raise ValueError("expected a mapping (camera_matrix / K, image_width / width, ...)")
    k = d.get("camera_matrix", {}).get("data") if isinstance(d.get("camera_matrix"), dict) else d.get("K")
    dist = d.get("distortion_coefficients", {}).get("data") if isinstance(d.get("distortion_coefficients"), dict) \
        else d.get("D", [])
    w, h = d.get("image_width", d.get("width")), d.get("image_height", d.get("height"))
    for name, v in (("image_width", w), ("image_height", h)):  # 640.9 is not read as 640
        if not isinstance(v, int) or isinstance(v, bool) or not 0 < v <= MAX_SIDE_PX:
            raise ValueError(f"{name}: {str(v)[:20]!r} is not a whole number of pixels in 1..{MAX_SIDE_PX}")
    try:
        K = np.asarray(k, float).reshape(3, 3)
        D = np.asarray(dist or [], float).ravel()
        scale = float(d.get("depth_scale", 0.001))
    except (TypeError, ValueError, OverflowError):
        raise ValueError("camera_matrix/K must be 9 numbers, depth_scale a number") from None
    if not (np.all(np.isfinite(K)) and K[0, 0] > 0 and K[1, 1] > 0 and np.allclose(K[2], [0, 0, 1], atol=1e-9)
            and K[1, 0] == 0 and math.isfinite(scale) and scale > 0 and np.all(np.isfinite(D)) and D.size <= 14):
        raise ValueError("intrinsics out of range (fx, fy > 0; K[1, 0] = 0; K[2] = [0, 0, 1]; "
                         "depth_scale > 0; at most 14 distortion coefficients)")
    return K, D, w, h, scale


def _pose(row: dict, where: str) -> np.ndarray | None:
    vals = [(row.get(c) or "").strip() for c in GT_COLUMNS]
    if not any(vals):
        return None
    try:
        x, y, z, qw, qx, qy, qz = (float(v) for v in vals)
    except ValueError:
        raise ValueError(f"{where}: ground truth needs all of {', '.join(GT_COLUMNS)} as numbers") from None
    q = np.array([qw, qx, qy, qz])
    n = float(np.linalg.norm(q))
    if not (np.all(np.isfinite(q)) and abs(n - 1.0) < 1e-3 and all(map(math.isfinite, (x, y, z)))):
        raise ValueError(f"{where}: the quaternion must be unit length and every value finite")
    return transform(quat_to_matrix(q / n), np.array([x, y, z]))


def _npy_header(path: Path) -> tuple[tuple[int, ...], np.dtype]:
    """(shape, dtype) of a .npy file from its header, checked against the file's size before any
    array is allocated (a 128-byte file may claim 10^12 elements)."""
    with open(path, "rb") as f:
        try:
            version = np.lib.format.read_magic(f)
            shape, _, dtype = (np.lib.format.read_array_header_1_0(f) if version == (1, 0)
                               else np.lib.format.read_array_header_2_0(f))
        except (ValueError, OSError, SyntaxError):
            raise ValueError("not a .npy array file") from None
        data_bytes = os.fstat(f.fileno()).st_size - f.tell()
    if dtype.hasobject:
        raise ValueError("a .npy depth must be a 2-D float array in metres (this one holds objects)")
    need = math.prod(shape) * dtype.itemsize
    if need != data_bytes:
        raise ValueError(f"its header promises {need} bytes of data, the file has {data_bytes}")
    return shape, dtype


def _depth(path: Path, scale: float) -> np.ndarray:
    if path.suffix == ".npy":
        shape, dtype = _npy_header(path)
        if len(shape) != 2 or not np.issubdtype(dtype, np.floating):
            raise ValueError("a .npy depth must be a 2-D float array in metres")
        return np.load(path, allow_pickle=False).astype(float)
    try:
        d = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    except cv2.error:  # the header declares more pixels than sdlrun.MAX_IMAGE_PIXELS
        d = None
    if d is None or d.ndim != 2 or d.dtype != np.uint16:
        raise ValueError("a PNG depth must be a single-channel 16-bit image")
    out = d.astype(float) * scale
    out[d == 0] = np.nan
    return out


@dataclass
class _Entry:
    """One frames.csv row, checked: the files it names and its truth."""

    where: str  # "<frames.csv>:<line>"
    frame: int
    color: Path
    depth: Path
    present: bool
    T_cam_cover: np.ndarray | None


@dataclass
class RecordedSet:
    """A checked recorded-frames directory: the intrinsics and one entry per frame. Iterating loads
    one frame at a time (a long recording is never held in memory whole)."""

    root: Path
    K: np.ndarray
    D: np.ndarray
    size_wh: tuple[int, int]
    depth_scale: float
    entries: list[_Entry]

    def __len__(self) -> int:
        return len(self.entries)

    def __iter__(self) -> Iterator[RecordedFrame]:
        W, H = self.size_wh
        maps = cv2.initUndistortRectifyMap(self.K, self.D, None, self.K, (W, H), cv2.CV_32FC1) \
            if self.D.size and np.any(self.D != 0) else None
        for e in self.entries:
            try:
                rgb, depth = self._load(e)
            except ValueError as err:  # changed on disk since the check
                raise RecordedInputError([f"{e.where}: {err}"]) from None
            if maps is not None:
                rgb = cv2.remap(rgb, maps[0], maps[1], cv2.INTER_LINEAR)
                depth = cv2.remap(depth.astype(np.float32), maps[0], maps[1], cv2.INTER_NEAREST,
                                  borderValue=float("nan")).astype(float)
            yield RecordedFrame(e.frame, rgb, depth, self.K, e.present, e.T_cam_cover)

    def _load(self, e: _Entry) -> tuple[np.ndarray, np.ndarray]:
        """(rgb, depth_m) of one entry; ValueError naming the file that is wrong."""
        try:
            bgr = cv2.imread(str(e.color), cv2.IMREAD_COLOR)
        except cv2.error:  # the header declares more pixels than sdlrun.MAX_IMAGE_PIXELS
            bgr = None
        if bgr is None:
            raise ValueError(f"color: {e.color}: not a readable image")
        try:
            depth = _depth(e.depth, self.depth_scale)
        except (ValueError, OSError) as err:
            raise ValueError(f"depth: {e.depth}: {err}") from None
        W, H = self.size_wh
        if bgr.shape[:2] != (H, W) or depth.shape != (H, W):
            raise ValueError(f"color {bgr.shape[1]}x{bgr.shape[0]}, depth {depth.shape[1]}x{depth.shape[0]}; "
                             f"camera_info.yaml says {W}x{H}")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), depth


def _entry(root: Path, row: dict, where: str, allow_absolute: bool) -> _Entry:
    """One frames.csv row as an entry; ValueError (with ``where``) when a cell or a file is wrong."""
    try:
        frame = int(row["frame"])
    except (TypeError, ValueError):
        raise ValueError(f"{where}: frame must be an integer") from None
    files = {}
    for col in ("color", "depth"):
        if not (row.get(col) or "").strip():
            raise ValueError(f"{where}: {col}: empty")
        p, why = confined_file(root, row[col].strip(), allow_absolute, "the recorded-frames directory")
        if p is None:
            raise ValueError(f"{where}: {col}: {root / (row.get(col) or '').strip()}: {why}")
        files[col] = p
    present = (row.get("present") or "1").strip().lower() in ("1", "true", "yes")
    return _Entry(where, frame, files["color"], files["depth"], present, _pose(row, where))


def _rows(reader: csv.DictReader, table: Path, problems: list[str]) -> Iterator[tuple[int, dict]]:
    """(line, row) of each data row; a row the csv module cannot read ends the table with a problem."""
    line = 1
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as e:
            problems.append(f"{table}:{line + 1}: not a readable CSV row ({str(e)[:80]})")
            return
        line += 1
        yield line, row


def index_recorded(root: Path, allow_absolute: bool = False) -> RecordedSet:
    """Check every input of ``root`` (module docstring) — each image is read once and dropped —
    before any is used; RecordedInputError with one line per problem. Files named in frames.csv
    stay inside ``root`` unless ``allow_absolute``."""
    root = Path(root)
    if not root.is_dir():
        raise RecordedInputError([f"{root}: not a directory (--recorded takes a recorded-frames directory)"])
    info, table = root / "camera_info.yaml", root / "frames.csv"
    for f in (info, table):
        if not f.is_file():
            raise RecordedInputError([f"{f}: {'not a regular file' if f.exists() else 'missing'} (a recorded-frames "
                                      "directory has the files camera_info.yaml and frames.csv)"])
    try:
        K, D, W, H, scale = _intrinsics(info)
    except ValueError as e:
        raise RecordedInputError([f"{info}: {e}"]) from None
    try:
        text = read_text_file(table, 10_000_000)
    except YamlInputError as e:
        raise RecordedInputError([f"{table}: {e.message}"]) from None
    rows = text.count("\n")
    if rows > MAX_FRAMES + 1:  # refused before a single image is read
        raise RecordedInputError([f"{table}: {rows - 1} rows, more than the {MAX_FRAMES} frames a directory may have"])
    reader = csv.DictReader(io.StringIO(text))
    try:
        fields = [c.strip() for c in reader.fieldnames or []]
    except csv.Error as e:
        raise RecordedInputError([f"{table}:1: not a readable CSV header ({str(e)[:80]})"]) from None
    reader.fieldnames = fields
    missing = [c for c in ("frame", "color", "depth") if c not in fields]
    if missing:
        raise RecordedInputError([f"{table}:1: missing column(s) {', '.join(missing)}"])
    out = RecordedSet(root, K, D, (W, H), scale, [])
    problems: list[str] = []
    seen: dict[int, str] = {}
    for line, row in _rows(reader, table, problems):
        if line - 1 > MAX_FRAMES:
            problems.append(f"{table}:{line}: more than {MAX_FRAMES} frames")
            break
        where = f"{table}:{line}"
        try:
            e = _entry(root, row, where, allow_absolute)
            if e.frame in seen:
                raise ValueError(f"{where}: frame {e.frame} repeats {seen[e.frame]}")
            seen[e.frame] = where
            out._load(e)  # readable, the right size; the arrays are dropped
        except ValueError as err:
            problems.append(str(err) if str(err).startswith(where) else f"{where}: {err}")
            continue
        except OSError as err:  # e.g. a name longer than the filesystem takes
            problems.append(f"{where}: {err.strerror or type(err).__name__}")
            continue
        out.entries.append(e)
    if problems:
        raise RecordedInputError(problems)
    if not out.entries:
        raise RecordedInputError([f"{table}: no frames"])
    return out


def read_recorded(root: Path, allow_absolute: bool = False) -> list[RecordedFrame]:
    """Every frame of ``root``, checked, in memory (small directories and tests; evaluation iterates
    :func:`index_recorded` instead)."""
    return list(index_recorded(root, allow_absolute))


def write_recorded(root: Path, K: np.ndarray, width: int, height: int, frames) -> Path:
    """Write ``frames`` — (frame, rgb, depth_m, present, T_cam_cover or None) — in the format above:
    colour PNG, depth as float32 ``.npy`` (metres: exact, so a read-back detects the same), the
    intrinsics and the ground truth."""
    root = Path(root)
    cam = ("image_width: {w}\nimage_height: {h}\ncamera_name: sdlrun_render\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
           "  data: [{k}]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
           "  data: [0, 0, 0, 0, 0]\ndepth_scale: 0.001\n").format(w=width, h=height,
                                                                 k=", ".join(f"{v:.17g}" for v in np.ravel(K)))
    write_atomic(root / "camera_info.yaml", cam)
    lines = ["frame,color,depth,present," + ",".join(GT_COLUMNS)]
    for frame, rgb, depth, present, T in frames:
        ok, png = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(rgb[..., :3]), cv2.COLOR_RGB2BGR))
        if not ok:
            raise RuntimeError("PNG encoding failed")
        write_atomic(root / "color" / f"{frame:06d}.png", png.tobytes())
        buf = io.BytesIO()
        np.save(buf, np.asarray(depth, np.float32))
        write_atomic(root / "depth" / f"{frame:06d}.npy", buf.getvalue())
        gt = ""
        if T is not None:
            q = quaternion_wxyz(T[:3, :3])
            gt = ",".join(f"{v:.17g}" for v in (*T[:3, 3], *q))
        lines.append(f"{frame},color/{frame:06d}.png,depth/{frame:06d}.npy,{int(present)}," + (gt or ",,,,,,"))
    write_atomic(root / "frames.csv", "\n".join(lines) + "\n")
    return root
