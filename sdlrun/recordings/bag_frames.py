"""RGB-D frames from a ROS bag for ``evaluate-vision --recorded BAG``: a colour topic
(``sensor_msgs/msg/Image`` rgb8, bgr8, rgba8, bgra8 or mono8, or ``CompressedImage`` JPEG/PNG), the
depth aligned to it (``Image`` 16UC1 in millimetres, as the RealSense wrapper publishes it, or
32FC1 in metres) and the colour camera's ``sensor_msgs/msg/CameraInfo``.

Each colour image is paired with the depth image nearest in header stamp, within ``max_skew_s``;
colour images without one are counted and skipped. :func:`index_bag_frames` reads the whole bag
once to check it (topics, types, encodings, sizes, pairs) before anything is written; iterating the
result reads it a second time and holds one pair of images at a time. The frames have no ground
truth (detection and timing are scored, pose errors are not).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from sdlrun.recordings.bag import bag_messages, header_stamp_ns, open_bag
from sdlrun.recordings.streams import RecordingError, recording_kind
from sdlrun.vision.recorded import RecordedFrame

__all__ = ["BagFrames", "CameraTopics", "index_bag_frames"]

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
INFO = "sensor_msgs/msg/CameraInfo"
_COLOR = {"rgb8": (3, None), "bgr8": (3, cv2.COLOR_BGR2RGB), "rgba8": (4, cv2.COLOR_RGBA2RGB),
          "bgra8": (4, cv2.COLOR_BGRA2RGB), "mono8": (1, cv2.COLOR_GRAY2RGB)}
_DEPTH = {"16UC1": (np.uint16, 0.001), "mono16": (np.uint16, 0.001), "32FC1": (np.float32, 1.0)}


@dataclass(frozen=True)
class CameraTopics:
    color: str = "/camera/color/image_raw"
    depth: str = "/camera/aligned_depth_to_color/image_raw"
    info: str = "/camera/color/camera_info"
    max_skew_s: float = 0.02


def _color(msg, where: str) -> np.ndarray:
    if msg.__msgtype__ == COMPRESSED:
        try:
            bgr = cv2.imdecode(np.frombuffer(bytes(msg.data), np.uint8), cv2.IMREAD_COLOR)
        except cv2.error:  # the header declares more pixels than sdlrun.MAX_IMAGE_PIXELS
            bgr = None
        if bgr is None:
            raise RecordingError([f"{where}: a compressed image that does not decode ({msg.format!r})"])
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    enc = str(msg.encoding)
    if enc not in _COLOR:
        raise RecordingError([f"{where}: colour encoding {enc!r} (expected one of {', '.join(_COLOR)})"])
    ch, conv = _COLOR[enc]
    a = _pixels(msg, np.uint8, ch, where)
    return a if conv is None else cv2.cvtColor(a, conv)


def _pixels(msg, dtype, channels: int, where: str) -> np.ndarray:
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    row = w * channels * np.dtype(dtype).itemsize
    data = np.asarray(msg.data, np.uint8)
    if h <= 0 or w <= 0 or step < row or data.size < h * step:
        raise RecordingError([f"{where}: {w}x{h} image, step {step}, with {data.size} bytes of data"])
    rows = data[:h * step].reshape(h, step)[:, :row]
    a = np.ascontiguousarray(rows).view(np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<"))
    return a.reshape(h, w, channels).astype(dtype) if channels > 1 else a.reshape(h, w).astype(dtype)


def _depth(msg, where: str) -> np.ndarray:
    enc = str(msg.encoding)
    if enc not in _DEPTH:
        raise RecordingError([f"{where}: depth encoding {enc!r} (expected 16UC1 in mm or 32FC1 in m)"])
    dtype, scale = _DEPTH[enc]
    raw = _pixels(msg, dtype, 1, where).astype(float) * scale
    return np.where((raw > 0) & np.isfinite(raw), raw, np.nan)


@dataclass
class BagFrames:
    """A checked bag of RGB-D frames (module docstring); iterate for :class:`RecordedFrame`."""

    path: Path
    topics: CameraTopics
    K: np.ndarray
    size_wh: tuple[int, int]
    pairs: list[tuple[int, int]]  # (colour stamp, depth stamp) ns
    unpaired: int

    def __len__(self) -> int:
        return len(self.pairs)

    def __iter__(self) -> Iterator[RecordedFrame]:
        want_color = dict(self.pairs)
        need = Counter(want_color.values())  # colour images still to come per depth image
        colors: dict[int, np.ndarray] = {}
        depths: dict[int, np.ndarray] = {}
        reader = open_bag(self.path)
        try:
            conns = [c for c in reader.connections if c.topic in (self.topics.color, self.topics.depth)]
            k = 0
            for topic, msg, _ in bag_messages(reader, conns, str(self.path)):
                s = header_stamp_ns(msg)
                if topic == self.topics.color and s in want_color and s not in colors:
                    colors[s] = _color(msg, f"{self.path}: {topic}")
                elif topic == self.topics.depth and need.get(s, 0) > 0:
                    depths[s] = _depth(msg, f"{self.path}: {topic}")
                for cs in sorted(cs for cs in colors if want_color[cs] in depths):
                    ds = want_color.pop(cs)
                    yield RecordedFrame(k, colors.pop(cs), depths[ds], self.K, True, None)
                    k += 1
                    need[ds] -= 1
                    if need[ds] == 0:
                        del depths[ds]
        finally:
            reader.close()


def index_bag_frames(path: Path, topics: CameraTopics = CameraTopics()) -> BagFrames:
    """Check a bag of RGB-D frames (module docstring); raises :class:`RecordingError` naming the
    file and topic."""
    src = str(path)
    if recording_kind(Path(path)) != "bag":
        raise RecordingError([f"{src}: not a ROS bag (.mcap, .db3, .bag or a bag directory)"])
    reader = open_bag(Path(path))
    try:
        by_topic = {c.topic: c for c in reader.connections}
        known = ", ".join(sorted(by_topic)[:12]) or "none"
        problems = []
        for name, types in ((topics.color, (IMAGE, COMPRESSED)), (topics.depth, (IMAGE,)), (topics.info, (INFO,))):
            c = by_topic.get(name)
            if c is None:
                problems.append(f"{src}: no topic {name} (topics in the recording: {known}; name yours with "
                                "--color-topic, --depth-topic, --camera-info-topic)")
            elif c.msgtype not in types:
                problems.append(f"{src}: {name} is {c.msgtype}, expected {' or '.join(types)}")
        if problems:
            raise RecordingError(problems)
        info, color_st, depth_st, shapes = None, [], [], set()
        conns = [by_topic[t] for t in (topics.color, topics.depth, topics.info)]
        for topic, msg, _ in bag_messages(reader, conns, src):
            where = f"{src}: {topic}"
            if topic == topics.info and info is None:
                info = msg
            elif topic == topics.color:
                color_st.append(header_stamp_ns(msg))
                shapes.add(_color(msg, where).shape[:2])
            elif topic == topics.depth:
                depth_st.append(header_stamp_ns(msg))
                shapes.add(_depth(msg, where).shape[:2])
    finally:
        reader.close()
    if info is None:
        raise RecordingError([f"{src}: {topics.info}: no messages"])
    K = np.asarray(info.k, float).reshape(3, 3)
    W, H = int(info.width), int(info.height)
    if not (np.all(np.isfinite(K)) and K[0, 0] > 0 and K[1, 1] > 0 and W > 0 and H > 0):
        raise RecordingError([f"{src}: {topics.info}: intrinsics k {K.ravel().tolist()} for {W}x{H} are not a camera"])
    if np.any(np.asarray(info.d, float) != 0):
        raise RecordingError([f"{src}: {topics.info}: distortion {list(info.d)}; a rectified stream (zero distortion, "
                              "e.g. the RealSense's colour) is expected"])
    bad = [s for s in shapes if s != (H, W)]
    if bad:
        raise RecordingError([f"{src}: images {bad[0][1]}x{bad[0][0]}, camera_info says {W}x{H} (is the depth "
                              "aligned to colour?)"])
    d = np.asarray(sorted(depth_st), np.int64)
    pairs, unpaired = [], 0
    for s in color_st:
        j = int(np.argmin(np.abs(d - s))) if d.size else -1
        if j >= 0 and abs(int(d[j]) - s) <= topics.max_skew_s * 1e9:
            pairs.append((s, int(d[j])))
        else:
            unpaired += 1
    if not pairs:
        raise RecordingError([f"{src}: no colour image has a depth image within {topics.max_skew_s * 1e3:g} ms "
                              f"({len(color_st)} colour, {len(depth_st)} depth)"])
    return BagFrames(Path(path), topics, K, (W, H), pairs, unpaired)
