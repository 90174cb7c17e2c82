"""The depth image's correction of the grasp (top edge of the cover) and collision-aware IK."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sdlrun.core.geometry.top_edge import top_edge_offset
from sdlrun.core.sensors.depth_sensor import DepthSensorSpec, degrade_depth
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.planning import ik_settings
from sdlrun.experiment.settings.sim import gripper_spec
from sdlrun.planning.ik import solve_ik
from sdlrun.robot.description import build_robot_urdf
from sdlrun.robot.model import ArmModel

SIZE = (0.03, 0.15, 0.21)
K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])
Z_COVER, Z_BACK = 0.5, 2.0
# the cover faces the camera at 0.5 m: its i axis along camera x, its up axis j along camera −y
T_CAM_COVER = np.eye(4)
T_CAM_COVER[:3, :3] = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
T_CAM_COVER[:3, 3] = [0.0, 0.0, Z_COVER]


def depth_image(top_offset_m: float) -> np.ndarray:
    """Ideal z-depth (640×480) of the cover plane whose top edge is ``top_offset_m`` above h/2."""
    v, u = np.mgrid[0:480, 0:640].astype(float)
    x, y = (u - 320.0) * Z_COVER / 600.0, (v - 240.0) * Z_COVER / 600.0
    on = (np.abs(x) <= SIZE[1] / 2) & (-y <= SIZE[2] / 2 + top_offset_m) & (-y >= -SIZE[2] / 2)
    return np.where(on, Z_COVER, Z_BACK)


def edge_row(top_offset_m: float) -> int:
    return int(round(240.0 - 600.0 * (SIZE[2] / 2 + top_offset_m) / Z_COVER))


@pytest.mark.parametrize("off", [-0.012, 0.0, 0.005, 0.015])
def test_top_edge_is_found_within_a_millimetre(off):
    dz = top_edge_offset(depth_image(off), K, T_CAM_COVER, SIZE)
    assert dz == pytest.approx(off, abs=1e-3)


def test_top_edge_is_unbiased_under_a_stereo_cameras_invalid_band_and_noise():
    z = depth_image(0.005) + np.random.default_rng(0).normal(0.0, 0.001, (480, 640))
    r = edge_row(0.005)
    z[r - 2:r + 3] = np.nan  # 2 px either side of the discontinuity have no depth
    assert top_edge_offset(z, K, T_CAM_COVER, SIZE) == pytest.approx(0.005, abs=1e-3)


def test_top_edge_is_not_guessed_when_the_image_does_not_show_it():
    z = depth_image(0.005)
    r = edge_row(0.005)
    near = z.copy()
    near[r:r + 30] = np.nan  # 25 mm without depth below the edge (e.g. nearer than the minimum range)
    assert top_edge_offset(near, K, T_CAM_COVER, SIZE) is None
    occluded = z.copy()
    occluded[r - 10:r + 30] = 0.3  # a finger in front of the edge
    assert top_edge_offset(occluded, K, T_CAM_COVER, SIZE) is None
    assert top_edge_offset(np.full_like(z, np.nan), K, T_CAM_COVER, SIZE) is None


def tilted(alpha_deg: float) -> np.ndarray:
    """T_cam_cover of the cover 0.5 m ahead, its top tipped away by ``alpha_deg`` (camera above it
    looking down: the book's top face is in view for alpha > 0)."""
    a = np.radians(alpha_deg)
    i, j = np.array([1.0, 0.0, 0.0]), np.array([0.0, -np.cos(a), -np.sin(a)])
    T = np.eye(4)
    T[:3, :3] = np.column_stack([i, j, np.cross(i, j)])
    T[:3, 3] = [0.0, 0.0, Z_COVER]
    return T


def raycast_book(T_cam_cover: np.ndarray, top_offset_m: float) -> np.ndarray:
    """z-depth (640×480) of a book box whose top is ``top_offset_m`` above the nominal h/2 (its bottom
    where the nominal one is), background at Z_BACK: the slab method on every pixel's ray."""
    t, w, h = SIZE
    R, o = T_cam_cover[:3, :3], T_cam_cover[:3, 3]
    # box frame axes = cover axes; its centre behind the cover by t/2, up by top_offset/2
    centre = o - R[:, 2] * t / 2 + R[:, 1] * top_offset_m / 2
    half = np.array([w / 2, (h + top_offset_m) / 2, t / 2])
    v, u = np.mgrid[0:480, 0:640].astype(float)
    d = np.stack([(u - 320.0) / 600.0, (v - 240.0) / 600.0, np.ones_like(u)], axis=-1) @ R  # ray, box frame
    o_b = (-centre) @ R
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (-half - o_b) / d, (half - o_b) / d
    t_near = np.nanmax(np.minimum(t1, t2), axis=-1)
    t_far = np.nanmin(np.maximum(t1, t2), axis=-1)
    hit = (t_far >= t_near) & (t_near > 0)
    return np.where(hit, t_near, Z_BACK)  # the ray's z component is 1: its parameter is the z-depth


D435_LIKE = DepthSensorSpec(baseline_m=0.05, subpixel=0.08, focal_px=424.0, min_z_m=0.0, edge_invalid_px=2,
                            edge_jump_m=0.05, dark_threshold=0, specular_threshold=256)


@pytest.mark.parametrize("alpha", [0.0, 20.0, 35.0])
@pytest.mark.parametrize("off", [-0.008, 0.0, 0.006])
def test_top_edge_seen_from_above_through_a_stereo_cameras_errors(alpha, off):
    # the top face in view (alpha > 0) must not pull the edge up; the invalid band and z^2 noise of a
    # D435-like camera must not pull it down
    T = tilted(alpha)
    ideal = raycast_book(T, off)
    noisy = degrade_depth(ideal, np.full(ideal.shape, 128, np.uint8), D435_LIKE, np.random.default_rng(1))
    for z in (ideal, noisy):
        assert top_edge_offset(z, K, T, SIZE) == pytest.approx(off, abs=1e-3)



@pytest.fixture(scope="module")
def arm() -> ArmModel:
    return ArmModel(build_robot_urdf(gripper_spec(defaults())))


Q = np.array([0.0, -1.9, 1.9, -1.571, -1.571, 0.0])
IK = ik_settings(defaults())


def test_ik_passes_over_solutions_in_collision(arm):
    p, R = arm.fk(Q)
    free = solve_ik(arm, p, R, Q, settings=IK, rng=np.random.default_rng(0))
    assert free.success and np.linalg.norm(free.q - Q) < 1e-6
    # the nearest branch "collides": another branch that reaches the same pose is returned
    other = solve_ik(arm, p, R, Q, settings=IK, rng=np.random.default_rng(0),
                     collision_free=lambda q: np.linalg.norm(q - Q) > 0.1)
    assert other.success and np.linalg.norm(other.q - Q) > 0.1
    p2, R2 = arm.fk(other.q)
    assert np.linalg.norm(p2 - p) < 1e-4 and np.allclose(R2, R, atol=1e-3)


def test_ik_with_every_solution_in_collision_says_so(arm):
    p, R = arm.fk(Q)
    r = solve_ik(arm, p, R, Q, settings=replace(IK, restarts=2), rng=np.random.default_rng(0),
                 collision_free=lambda q: False)
    assert not r.success and r.q is None
    n = int(r.reason.split()[1])
    assert r.reason == f"all {n} IK solutions in collision" and n >= 8
