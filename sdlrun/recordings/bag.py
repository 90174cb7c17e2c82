"""Reading a ROS bag into :class:`~sdlrun.recordings.streams.Streams` with ``rosbags`` (pure Python,
no ROS installation): a ROS 2 bag directory (MCAP or SQLite 3), a bare ``.mcap`` or ``.db3`` file,
or a ROS 1 ``.bag``.

Topics read (names from :class:`Topics`): the wrench (``geometry_msgs/msg/WrenchStamped``), ``/tf``
and ``/tf_static`` (``tf2_msgs/msg/TFMessage``), optionally a tool pose and a reference pose
(``geometry_msgs/msg/PoseStamped`` or ``PointStamped``) and the joint states (``sensor_msgs/msg/JointState``). Stamps
are the messages' header stamps (the bag's receive time where a header stamp is zero).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sdlrun.recordings.streams import BAG_SUFFIXES, RecordingError, Series, Streams
from sdlrun.recordings.tf_tree import TransformBuffer, TransformError
from sdlrun.robot.ur5e import ARM_JOINTS

__all__ = ["BAG_SUFFIXES", "MAX_MESSAGES", "Topics", "bag_messages", "header_stamp_ns", "open_bag", "read_bag",
           "require_rosbags"]

#: messages read per topic, at most (a 10-minute recording at 1 kHz is 600 000)
MAX_MESSAGES = 2_000_000

WRENCH = ("geometry_msgs/msg/WrenchStamped",)
TF = ("tf2_msgs/msg/TFMessage", "tf/msg/tfMessage")
POSE = ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PointStamped")
JOINTS = ("sensor_msgs/msg/JointState",)


@dataclass(frozen=True)
class Topics:
    """Which topics carry what (``sdlrun import``'s flags). ``joint_states_required``: the user named
    the topic, so its absence is an error (the default topic may be absent)."""

    wrench: str = "/force_torque_sensor_broadcaster/wrench"
    pose: str | None = None
    reference: str | None = None
    joint_states: str = "/joint_states"
    joint_states_required: bool = False
    tf: str = "/tf"
    tf_static: str = "/tf_static"


def require_rosbags() -> None:
    """Raise one line when the ``ros`` extra is not installed."""
    try:
        import rosbags  # noqa: F401
    except ImportError:
        raise RecordingError(["ROS bags need rosbags: pip install 'sdlrun[ros]'"]) from None


def header_stamp_ns(msg, logtime_ns: int = 0) -> int:
    """A message's header stamp (ns); ``logtime_ns`` (the bag's receive time) where it is zero."""
    st = msg.header.stamp
    ns = int(st.sec) * 1_000_000_000 + int(getattr(st, "nanosec", getattr(st, "nsec", 0)))
    return ns if ns > 0 else int(logtime_ns)


def open_bag(path: Path):
    """An open ``rosbags`` AnyReader of ``path``; :class:`RecordingError` naming the file when it
    cannot be opened (rosbags, mcap, sqlite and zstd each raise their own errors for a damaged file)."""
    require_rosbags()
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    try:
        reader = AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as e:  # noqa: BLE001 - any reader error is a damaged or foreign file
        raise RecordingError([f"{path}: not a readable bag, or truncated ({type(e).__name__}: {str(e)[:160]})"]
                             ) from None
    return reader


def bag_messages(reader, connections, source: str):
    """(topic, deserialised message, receive time ns) of ``connections`` in time order; a chunk that
    does not read or a message that does not decode as its type is :class:`RecordingError` naming
    ``source`` (errors raised by the caller's loop body pass through untouched)."""
    it = reader.messages(connections=connections)
    while True:
        try:
            c, t_log, raw = next(it)
            msg = reader.deserialize(raw, c.msgtype)
        except StopIteration:
            return
        except Exception as e:  # noqa: BLE001 - a truncated chunk, a message that does not decode
            raise RecordingError([f"{source}: damaged or truncated ({type(e).__name__}: {str(e)[:160]})"]) from None
        yield c.topic, msg, t_log


class _Collect:
    """Messages of the selected topics as lists, dispatched by topic."""

    def __init__(self, topics: Topics):
        self.topics = topics
        self.wrench: list[tuple[int, tuple, str]] = []
        self.pose: dict[str, list[tuple[int, tuple, str]]] = {}
        self.joints: list[tuple[int, list, list, list, list]] = []
        self.tf: dict[tuple[str, str, bool], list[tuple[int, tuple, tuple]]] = {}

    def take(self, topic: str, msg, t_log: int) -> None:
        t = self.topics
        if topic == t.wrench:
            f = msg.wrench.force
            self.wrench.append((header_stamp_ns(msg, t_log), (f.x, f.y, f.z), msg.header.frame_id))
        if topic in (t.tf, t.tf_static):
            for tr in msg.transforms:
                key = (tr.header.frame_id.lstrip("/"), tr.child_frame_id.lstrip("/"), topic == t.tf_static)
                p, q = tr.transform.translation, tr.transform.rotation
                self.tf.setdefault(key, []).append((header_stamp_ns(tr, t_log), (p.x, p.y, p.z),
                                                    (q.w, q.x, q.y, q.z)))
        if topic in (t.pose, t.reference):
            p = msg.pose.position if hasattr(msg, "pose") else msg.point
            self.pose.setdefault(topic, []).append((header_stamp_ns(msg, t_log), (p.x, p.y, p.z),
                                                    msg.header.frame_id.lstrip("/")))
        if topic == t.joint_states:
            self.joints.append((header_stamp_ns(msg, t_log), list(msg.name), list(msg.position), list(msg.velocity),
                                list(msg.effort)))


def _check_topics(source: str, reader, topics: Topics) -> list:
    """The connections to read; raises naming every missing topic or wrong type."""
    by_topic: dict[str, list] = {}
    for c in reader.connections:
        by_topic.setdefault(c.topic, []).append(c)
    known = ", ".join(sorted(by_topic)[:12]) or "none"
    problems = []
    wanted = [(topics.wrench, WRENCH, True), (topics.tf, TF, False), (topics.tf_static, TF, False),
              (topics.pose, POSE, True), (topics.reference, POSE, True),
              (topics.joint_states, JOINTS, topics.joint_states_required)]
    chosen = []
    for name, types, required in wanted:
        if name is None:
            continue
        conns = by_topic.get(name, [])
        if not conns:
            if required:
                problems.append(f"{source}: no topic {name} (topics in the recording: {known})")
            continue
        bad = [c.msgtype for c in conns if c.msgtype not in types]
        if bad:
            problems.append(f"{source}: {name} is {bad[0]}, expected {' or '.join(types)}")
            continue
        n = sum(int(c.msgcount) for c in conns)
        if n > MAX_MESSAGES:
            problems.append(f"{source}: {name} has {n} messages, more than the {MAX_MESSAGES} read per topic")
        chosen.extend(conns)
    if problems:
        raise RecordingError(problems)
    return chosen


def _joint_series(source: str, topic: str, rows: list, t0: int) -> Series:
    """q, q̇, τ (n, 18) in the UR5e's joint order when the names are the UR's, else the first six."""
    out = np.full((len(rows), 18), np.nan)
    for i, (_, names, pos, vel, eff) in enumerate(rows):
        idx = [names.index(j) for j in ARM_JOINTS] if all(j in names for j in ARM_JOINTS) else list(range(6))
        for block, values in enumerate((pos, vel, eff)):
            if len(values) >= max(idx) + 1:
                out[i, 6 * block:6 * block + 6] = [values[k] for k in idx]
    if np.all(np.isnan(out[:, :6])):
        raise RecordingError([f"{source}: {topic}: no message carries six joint positions"])
    return Series(topic, (np.array([r[0] for r in rows], np.int64) - t0) * 1e-9, out)


def read_bag(path: Path, topics: Topics) -> Streams:
    """The :class:`Streams` of a bag (module docstring); raises :class:`RecordingError` naming the
    file and topic for a file that cannot be read, a missing topic, a wrong type or bad transforms."""
    source = str(path)
    reader = open_bag(path)
    try:
        got = _Collect(topics)
        for topic, msg, t_log in bag_messages(reader, _check_topics(source, reader, topics), source):
            got.take(topic, msg, t_log)
        duration_s = reader.duration * 1e-9
    finally:
        reader.close()
    return _streams(source, topics, got, duration_s)


def _streams(source: str, topics: Topics, got: _Collect, duration_s: float) -> Streams:
    if not got.wrench:
        raise RecordingError([f"{source}: {topics.wrench}: no messages"])
    frames = {f for _, _, f in got.wrench}
    if len(frames) > 1:
        raise RecordingError([f"{source}: {topics.wrench}: the header frame changes ({', '.join(sorted(frames))})"])
    t0 = got.wrench[0][0]
    wrench = Series(topics.wrench, (np.array([w[0] for w in got.wrench], np.int64) - t0) * 1e-9,
                    np.array([w[1] for w in got.wrench], float), frames.pop().lstrip("/"))
    tf = TransformBuffer(tolerance_s=1e-6)  # a microsecond: the rounding of the grid, never a real extrapolation
    try:
        for (parent, child, static), rows in got.tf.items():
            tf.add(parent, child, (np.array([r[0] for r in rows], np.int64) - t0) * 1e-9,
                   [r[1] for r in rows], [r[2] for r in rows], static=static)
    except TransformError as e:
        raise RecordingError([f"{source}: {topics.tf}: {e}"]) from None
    poses = {}
    for name in (topics.pose, topics.reference):
        rows = got.pose.get(name) if name else None
        if name and not rows:
            raise RecordingError([f"{source}: {name}: no messages"])
        if rows:
            poses[name] = Series(name, (np.array([r[0] for r in rows], np.int64) - t0) * 1e-9,
                                 np.array([r[1] for r in rows], float), rows[0][2])
    joints = _joint_series(source, topics.joint_states, got.joints, t0) if got.joints else None
    return Streams(source, wrench, tf, poses.get(topics.pose), poses.get(topics.reference), None, joints,
                   {"format": "ros bag", "duration_s": duration_s, "start_stamp_ns": int(t0),
                    "tf_edges": sorted(f"{p}->{c}{' (static)' if s else ''}" for p, c, s in got.tf)})
