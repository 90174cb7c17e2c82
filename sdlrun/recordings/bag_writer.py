"""Writing ROS 2 messages into an MCAP file with ``rosbags`` (CDR, the schemas embedded, so Foxglove,
rviz2 via ``ros2 bag play`` and the ``mcap`` reader all read it).

:class:`McapWriter` writes a rosbag2 directory in a private temporary directory and moves its
``.mcap`` to the target at :meth:`close` (``os.replace``): an interrupted export leaves no partial
file. The message constructors take numpy values in sdlrun's conventions (quaternions w, x, y, z)
and build ROS messages (x, y, z, w).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["McapWriter"]


def _time(ts, stamp_ns: int):
    return ts.types["builtin_interfaces/msg/Time"](sec=int(stamp_ns // 1_000_000_000),
                                                    nanosec=int(stamp_ns % 1_000_000_000))


def _latched():
    """The QoS ``/tf_static`` is published with (reliable, transient local, keep last 1), so that
    ``ros2 bag play`` latches it for subscribers that join late, as tf2's static broadcaster does."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

    never = QosTime(0x7FFFFFFF, 0xFFFFFFFF)
    return (Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, never, never,
                QosLiveliness.AUTOMATIC, never, False),)


class McapWriter:
    """A ROS 2 MCAP file being written (module docstring). Use as a context manager; ``write`` a
    topic's message at a stamp (ns); the typed constructors below build the messages."""

    def __init__(self, path: Path):
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore

        self.path = Path(path)
        self.ts = get_typestore(Stores.ROS2_HUMBLE)
        self._tmp = Path(tempfile.mkdtemp(prefix=".sdlrun-export-", dir=self.path.parent))
        self._bag = self._tmp / "bag"
        self._writer = Writer(self._bag, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._conns: dict[str, object] = {}
        self.counts: dict[str, int] = {}

    def __enter__(self) -> McapWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def write(self, topic: str, msg, stamp_ns: int) -> None:
        c = self._conns.get(topic)
        if c is None:
            qos = _latched() if topic == "/tf_static" else ()
            c = self._conns[topic] = self._writer.add_connection(topic, msg.__msgtype__, typestore=self.ts,
                                                                 offered_qos_profiles=qos)
        self._writer.write(c, int(stamp_ns), self.ts.serialize_cdr(msg, msg.__msgtype__))
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def close(self) -> None:
        self._writer.close()
        mcap = next(self._bag.glob("*.mcap"))
        os.replace(mcap, self.path)
        shutil.rmtree(self._tmp, ignore_errors=True)

    def abort(self) -> None:
        try:
            self._writer.close()
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)

    # -- message constructors --------------------------------------------------------------------

    def header(self, stamp_ns: int, frame: str):
        return self.ts.types["std_msgs/msg/Header"](stamp=_time(self.ts, stamp_ns), frame_id=frame)

    def _vec(self, v):
        return self.ts.types["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def _quat(self, q_wxyz):
        w, x, y, z = (float(c) for c in q_wxyz)
        return self.ts.types["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)

    def wrench(self, stamp_ns: int, frame: str, force_N, torque_Nm=(0.0, 0.0, 0.0)):
        T = self.ts.types
        return T["geometry_msgs/msg/WrenchStamped"](header=self.header(stamp_ns, frame), wrench=T[
            "geometry_msgs/msg/Wrench"](force=self._vec(force_N), torque=self._vec(torque_Nm)))

    def vector(self, stamp_ns: int, frame: str, v):
        return self.ts.types["geometry_msgs/msg/Vector3Stamped"](header=self.header(stamp_ns, frame),
                                                                 vector=self._vec(v))

    def pose(self, stamp_ns: int, frame: str, p_m, q_wxyz=(1.0, 0.0, 0.0, 0.0)):
        T = self.ts.types
        pt = T["geometry_msgs/msg/Point"](x=float(p_m[0]), y=float(p_m[1]), z=float(p_m[2]))
        return T["geometry_msgs/msg/PoseStamped"](header=self.header(stamp_ns, frame), pose=T[
            "geometry_msgs/msg/Pose"](position=pt, orientation=self._quat(q_wxyz)))

    def point(self, stamp_ns: int, frame: str, p_m):
        T = self.ts.types
        return T["geometry_msgs/msg/PointStamped"](header=self.header(stamp_ns, frame), point=T[
            "geometry_msgs/msg/Point"](x=float(p_m[0]), y=float(p_m[1]), z=float(p_m[2])))

    def uint8(self, value: int):
        return self.ts.types["std_msgs/msg/UInt8"](data=int(value))

    def tf(self, stamp_ns: int, edges):
        """A TFMessage of ``edges``: (parent, child, p (3,) m, q (4,) w, x, y, z) each."""
        T = self.ts.types
        return T["tf2_msgs/msg/TFMessage"](transforms=[
            T["geometry_msgs/msg/TransformStamped"](header=self.header(stamp_ns, parent), child_frame_id=child,
                                                    transform=T["geometry_msgs/msg/Transform"](
                                                        translation=self._vec(p), rotation=self._quat(q)))
            for parent, child, p, q in edges])

    def joint_state(self, stamp_ns: int, names, q, qd, tau):
        return self.ts.types["sensor_msgs/msg/JointState"](
            header=self.header(stamp_ns, ""), name=list(names), position=np.ascontiguousarray(q, np.float64),
            velocity=np.ascontiguousarray(qd, np.float64), effort=np.ascontiguousarray(tau, np.float64))

    def image(self, stamp_ns: int, frame: str, array: np.ndarray, encoding: str):
        a = np.ascontiguousarray(array)
        channels = 1 if a.ndim == 2 else a.shape[2]
        return self.ts.types["sensor_msgs/msg/Image"](
            header=self.header(stamp_ns, frame), height=a.shape[0], width=a.shape[1], encoding=encoding,
            is_bigendian=0, step=a.shape[1] * channels * a.dtype.itemsize, data=a.view(np.uint8).reshape(-1))

    def camera_info(self, stamp_ns: int, frame: str, K: np.ndarray, width: int, height: int):
        T = self.ts.types
        K = np.asarray(K, float)
        P = np.zeros((3, 4))
        P[:, :3] = K
        return T["sensor_msgs/msg/CameraInfo"](
            header=self.header(stamp_ns, frame), height=int(height), width=int(width), distortion_model="plumb_bob",
            d=np.zeros(5), k=K.reshape(-1), r=np.eye(3).reshape(-1), p=P.reshape(-1), binning_x=0, binning_y=0,
            roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))

    def box_markers(self, stamp_ns: int, frame: str, boxes):
        """A MarkerArray of cubes: ``boxes`` (name, half extents (3,) m, T_frame_box (4, 4)) each."""
        from sdlrun.core.geometry.planar_pose import quaternion_wxyz

        T = self.ts.types
        markers = []
        for i, (name, half, Tb) in enumerate(boxes):
            p, q = Tb[:3, 3], quaternion_wxyz(Tb[:3, :3])
            markers.append(T["visualization_msgs/msg/Marker"](
                header=self.header(stamp_ns, frame), ns=str(name), id=i, type=1, action=0,
                pose=T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](
                    x=float(p[0]), y=float(p[1]), z=float(p[2])), orientation=self._quat(q)),
                scale=self._vec(2 * np.asarray(half, float)),
                color=T["std_msgs/msg/ColorRGBA"](r=0.3, g=0.5, b=0.9, a=0.5),
                lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False, points=[],
                colors=[], texture_resource="", texture=T["sensor_msgs/msg/CompressedImage"](
                    header=self.header(stamp_ns, frame), format="", data=np.zeros(0, np.uint8)),
                uv_coordinates=[], text="", mesh_resource="", mesh_file=T["visualization_msgs/msg/MeshFile"](
                    filename="", data=np.zeros(0, np.uint8)), mesh_use_embedded_materials=False))
        return T["visualization_msgs/msg/MarkerArray"](markers=markers)
