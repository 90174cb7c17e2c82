"""The transform buffer (recordings/tf_tree.py) against composed matrices and closed-form rotations."""

import numpy as np
import pytest

from sdlrun.core.geometry.frames import inverse, rot_x, rot_y, rot_z, transform
from sdlrun.core.geometry.planar_pose import quaternion_wxyz
from sdlrun.recordings.tf_tree import TransformBuffer, TransformError, quat_wxyz_to_matrices, slerp_wxyz


def _T(R, p):
    return transform(R, np.asarray(p, float))


def _add(buf, parent, child, T, stamps=None, static=False):
    stamps = np.zeros(1) if stamps is None else np.asarray(stamps, float)
    n = stamps.size
    buf.add(parent, child, stamps, np.tile(T[:3, 3], (n, 1)), np.tile(quaternion_wxyz(T[:3, :3]), (n, 1)),
            static=static)


def test_lookup_composes_through_the_common_ancestor():
    """T_a_b = inv(T_root_a) T_root_b for frames on two branches, in either direction."""
    T_w_base = _T(rot_z(0.3), [1.0, 2.0, 0.1])
    T_base_tool = _T(rot_x(2.5) @ rot_z(0.4), [0.4, -0.1, 0.5])
    T_tool_sensor = _T(rot_z(np.pi / 2), [0.0, 0.0, 0.03])
    T_w_cam = _T(rot_y(-0.7), [0.2, 0.3, 1.4])
    buf = TransformBuffer()
    _add(buf, "world", "base", T_w_base, static=True)
    _add(buf, "base", "tool0", T_base_tool, [0.0, 1.0])
    _add(buf, "tool0", "ft", T_tool_sensor, static=True)
    _add(buf, "world", "cam", T_w_cam, static=True)
    got = buf.lookup("base", "ft", [0.5])[0]
    np.testing.assert_allclose(got, T_base_tool @ T_tool_sensor, atol=1e-12)
    got = buf.lookup("cam", "ft", [0.2])[0]
    np.testing.assert_allclose(got, inverse(T_w_cam) @ T_w_base @ T_base_tool @ T_tool_sensor, atol=1e-12)
    np.testing.assert_allclose(buf.lookup("ft", "cam", [0.2])[0], inverse(got), atol=1e-12)
    np.testing.assert_allclose(buf.lookup("tool0", "tool0", [0.2])[0], np.eye(4), atol=1e-15)


def test_interpolation_is_linear_in_translation_and_slerp_in_rotation():
    """Halfway between rot_z(0) and rot_z(1.2) is rot_z(0.6); a quarter of the way, rot_z(0.3)."""
    buf = TransformBuffer()
    buf.add("a", "b", [0.0, 2.0], [[0, 0, 0], [2, -4, 6]],
            [quaternion_wxyz(np.eye(3)), quaternion_wxyz(rot_z(1.2))])
    T = buf.lookup("a", "b", [1.0, 0.5])
    np.testing.assert_allclose(T[0, :3, 3], [1, -2, 3], atol=1e-12)
    np.testing.assert_allclose(T[0, :3, :3], rot_z(0.6), atol=1e-12)
    np.testing.assert_allclose(T[1, :3, :3], rot_z(0.3), atol=1e-12)


def test_slerp_takes_the_shorter_arc():
    q0 = quaternion_wxyz(rot_z(0.1))
    q1 = -quaternion_wxyz(rot_z(0.5))  # the same rotation, the other hemisphere
    mid = slerp_wxyz(q0[None], q1[None], np.array([0.5]))
    np.testing.assert_allclose(quat_wxyz_to_matrices(mid)[0], rot_z(0.3), atol=1e-12)


def test_errors_name_the_frames():
    buf = TransformBuffer()
    _add(buf, "base", "tool0", _T(np.eye(3), [0, 0, 0]), [0.0, 1.0])
    _add(buf, "map", "camera", _T(np.eye(3), [0, 0, 0]), static=True)
    with pytest.raises(TransformError, match=r"base -> tool0: lookup at t = 0.000..1.500 s outside its stamps "
                                             r"0.000..1.000 s \(extrapolation\)"):
        buf.lookup("base", "tool0", [0.0, 1.5])
    with pytest.raises(TransformError, match=r"no transform path between 'tool0' and 'camera' \(their trees have "
                                             r"roots 'base' and 'map'\)"):
        buf.lookup("tool0", "camera", [0.5])
    with pytest.raises(TransformError, match=r"unknown frame 'flange' \(frames in the recording: base, camera, map, "
                                             r"tool0\)"):
        buf.lookup("base", "flange", [0.5])
    with pytest.raises(TransformError, match=r"frame 'tool0' has two parents, 'base' and 'world'"):
        _add(buf, "world", "tool0", np.eye(4), static=True)
    with pytest.raises(TransformError, match="form a loop"):
        _add(buf, "tool0", "base", np.eye(4), static=True)


def test_samples_are_sorted_and_merged():
    """Samples out of order (two publishers) are sorted; a repeated stamp keeps the later sample."""
    buf = TransformBuffer()
    q = quaternion_wxyz(np.eye(3))
    buf.add("a", "b", [2.0, 0.0], [[2, 0, 0], [0, 0, 0]], [q, q])
    buf.add("a", "b", [1.0, 2.0], [[1, 0, 0], [4, 0, 0]], [q, q])
    np.testing.assert_allclose(buf.lookup("a", "b", [0.5, 1.5])[:, 0, 3], [0.5, 2.5])
    assert buf.span("a", "b") == (0.0, 2.0)
