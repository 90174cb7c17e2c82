"""Recordings written for the tests: a bag (or a ur_rtde CSV) of the closed-form target model under a
push, with sensor noise, a rotated tool and sensor frame and chosen topic names. The truth is known,
so the import's figures can be compared with it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sdlrun.core.dynamics.model import predict_deviation
from sdlrun.core.geometry.frames import rot_x, rot_z
from sdlrun.core.geometry.planar_pose import quaternion_wxyz
from sdlrun.recordings.bag_writer import McapWriter

GAINS = (5.0, 50.0, 100.0)  # configs/hold_step.yaml's M_d, B_d, K_d
R_BASE_TOOL = rot_z(0.7) @ rot_x(2.6)  # a tool pointing down and turned: the wrench is not in base axes
R_TOOL_SENSOR = rot_z(np.pi / 2)  # the sensor frame turned about the flange axis
P0_M = np.array([0.45, 0.10, 0.30])
T0_NS = 1_700_000_000_000_000_000  # stamps as a robot's wall clock gives them


@dataclass
class Truth:
    t_s: np.ndarray
    F_base_N: np.ndarray  # (n, 3) applied push, base axes
    dev_m: np.ndarray  # (n, 3) closed-form deviation
    x_m: np.ndarray  # (n, 3) tool position in the base frame (noise-free)

    @property
    def peak_cm(self) -> float:
        return 100 * float(np.linalg.norm(self.dev_m, axis=1).max())


def closed_form_push(rate_hz: float = 500.0, duration_s: float = 8.0, magnitude_N: float = 12.0,
                     direction=(0.3, -1.0, 0.2), start_s: float = 1.0, hold_s: float = 2.0, ramp_s: float = 0.05
                     ) -> Truth:
    """The target model M ẍ + B ẋ + K x = F driven by a ramped push (trapezoid in time)."""
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    u = np.asarray(direction, float) / np.linalg.norm(direction)
    s = np.clip((t - start_s) / ramp_s, 0, 1) - np.clip((t - start_s - hold_s) / ramp_s, 0, 1)
    F = magnitude_N * s[:, None] * u
    dev = predict_deviation(*GAINS, t, F)
    return Truth(t, F, dev, P0_M + dev)


def write_push_bag(path: Path, truth: Truth, *, seed: int = 0, force_noise_N: float = 0.3,
                   position_noise_m: float = 5e-5, wrench_topic: str = "/ft/wrench",
                   joint_topic: str | None = "/arm/joint_states", reaction: bool = False,
                   drop: slice | None = None, tf_parent: str = "base", sensor_parent: str = "tool0") -> Path:
    """An MCAP with /tf (base → tool0, dynamic), /tf_static (tool0 → ft_sensor) and the wrench in the
    sensor frame; joint states with the UR names in another order."""
    rng = np.random.default_rng(seed)
    n = truth.t_s.size
    R_bs = R_BASE_TOOL @ R_TOOL_SENSOR
    F_sensor = np.einsum("ji,nj->ni", R_bs, truth.F_base_N) + force_noise_N * rng.standard_normal((n, 3))
    if reaction:
        F_sensor = -F_sensor
    x = truth.x_m + position_noise_m * rng.standard_normal((n, 3))
    q_tool = quaternion_wxyz(R_BASE_TOOL)
    keep = np.ones(n, bool)
    if drop is not None:
        keep[drop] = False
    names = ["wrist_3_joint", "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
             "wrist_2_joint"]
    with McapWriter(path) as w:
        w.write("/tf_static", w.tf(T0_NS, [(sensor_parent, "ft_sensor", np.zeros(3), quaternion_wxyz(R_TOOL_SENSOR))]),
                T0_NS)
        for k in np.nonzero(keep)[0]:
            ns = T0_NS + int(round(truth.t_s[k] * 1e9))
            w.write("/tf", w.tf(ns, [(tf_parent, "tool0", x[k], q_tool)]), ns)
            w.write(wrench_topic, w.wrench(ns, "ft_sensor", F_sensor[k]), ns)
            if joint_topic and k % 4 == 0:
                q = 0.1 * np.arange(6) + 0.01 * truth.t_s[k]
                w.write(joint_topic, w.joint_state(ns, names, np.roll(q, 1), np.zeros(6), np.zeros(6)), ns)
    return path


def write_rtde_csv(path: Path, truth: Truth, *, seed: int = 0, force_noise_N: float = 0.3,
                   columns: tuple[str, ...] | None = None) -> Path:
    """A ur_rtde startFileRecording-style CSV of the same push (base frame)."""
    rng = np.random.default_rng(seed)
    n = truth.t_s.size
    F = truth.F_base_N + force_noise_N * rng.standard_normal((n, 3))
    cols = {"timestamp": 1234.5 + truth.t_s}
    for i in range(3):
        cols[f"actual_TCP_pose_{i}"] = truth.x_m[:, i]
    for i in range(3, 6):
        cols[f"actual_TCP_pose_{i}"] = np.zeros(n)
    for i in range(3):
        cols[f"actual_TCP_force_{i}"] = F[:, i]
    for i in range(3, 6):
        cols[f"actual_TCP_force_{i}"] = np.zeros(n)
    for i in range(6):
        cols[f"actual_q_{i}"] = np.full(n, 0.1 * i)
    names = [c for c in cols if columns is None or c in columns]
    lines = [",".join(names)] + [",".join(f"{cols[c][k]:.9g}" for c in names) for k in range(n)]
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def write_push_bag_other(path: Path, truth: Truth, kind: str) -> Path:
    """The same push (noise-free, frames as in :func:`write_push_bag`) as a ROS 2 SQLite 3 bag directory
    (``kind='db3'``) or a ROS 1 bag (``kind='ros1'``), written with rosbags' own writers."""
    from rosbags.typesys import Stores, get_typestore

    ros1 = kind == "ros1"
    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    if ros1:  # rosbags' Noetic store has no tf2_msgs; a ROS 1 bag carries its definitions, so the reader needs none
        from rosbags.typesys import get_types_from_msg

        ts.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"))
    T = ts.types
    if ros1:
        from rosbags.rosbag1 import Writer

        writer = Writer(path)
    else:
        from rosbags.rosbag2 import Writer

        writer = Writer(path, version=9)
    R_bs = R_BASE_TOOL @ R_TOOL_SENSOR
    F_sensor = np.einsum("ji,nj->ni", R_bs, truth.F_base_N)
    q_tool = quaternion_wxyz(R_BASE_TOOL)
    q_sensor = quaternion_wxyz(R_TOOL_SENSOR)

    def header(ns, frame):
        stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        return T["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id=frame) if ros1 else \
            T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def vec(v):
        return T["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def tf(ns, parent, child, p, q):
        tr = T["geometry_msgs/msg/Transform"](translation=vec(p), rotation=T["geometry_msgs/msg/Quaternion"](
            x=float(q[1]), y=float(q[2]), z=float(q[3]), w=float(q[0])))
        return T["tf2_msgs/msg/TFMessage"](transforms=[T["geometry_msgs/msg/TransformStamped"](
            header=header(ns, parent), child_frame_id=child, transform=tr)])

    ser = ts.serialize_ros1 if ros1 else ts.serialize_cdr
    with writer as w:
        conns = {name: w.add_connection(name, t, typestore=ts) for name, t in (
            ("/tf_static", "tf2_msgs/msg/TFMessage"), ("/tf", "tf2_msgs/msg/TFMessage"),
            ("/ft/wrench", "geometry_msgs/msg/WrenchStamped"))}

        def put(topic, msg, ns):
            w.write(conns[topic], ns, ser(msg, msg.__msgtype__))

        put("/tf_static", tf(T0_NS, "tool0", "ft_sensor", np.zeros(3), q_sensor), T0_NS)
        for k in range(truth.t_s.size):
            ns = T0_NS + int(round(truth.t_s[k] * 1e9))
            put("/tf", tf(ns, "base", "tool0", truth.x_m[k], q_tool), ns)
            put("/ft/wrench", T["geometry_msgs/msg/WrenchStamped"](header=header(ns, "ft_sensor"), wrench=T[
                "geometry_msgs/msg/Wrench"](force=vec(F_sensor[k]), torque=vec(np.zeros(3)))), ns)
    return path
