"""The virtual wall on the admittance (issue 28): the law against closed forms, and its bounds
against a box at a known distance in the planning scene."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from sdlrun.core.dynamics.virtual_wall import CONE_COS, DirectionalWall, wall_directions
from sdlrun.sim.bullet.planning_scene import BulletCollisionScene

K_W, B_W = 3000.0, 200.0


def _wall(bound_x_m: float, others_m: float = 1.0) -> DirectionalWall:
    b = np.full((3, 10), others_m)
    b[:, 0] = bound_x_m  # +x
    return DirectionalWall(wall_directions(), b, 0.1, K_W, B_W)


def test_every_displacement_direction_has_a_bound_within_its_cone():
    u = wall_directions()
    rng = np.random.default_rng(3)
    n = rng.normal(size=(2000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert np.all((n @ u.T).max(axis=1) >= CONE_COS)  # the fallback (min over all) is never needed
    assert np.all(np.degrees(np.arccos((n @ u.T).max(axis=1))) < 55.0)


def test_the_wall_pushes_back_only_past_its_bound_and_never_pulls():
    w = _wall(0.05)
    past = np.array([0.06, 0.0, 0.0, 0.1, 0.3, 0.0])  # 1 cm past, moving out at 0.1 m/s (and sideways)
    np.testing.assert_allclose(w.force(0.0, past), [-(K_W * 0.01 + B_W * 0.1), 0.0, 0.0])
    assert w.limited_steps == 1
    returning = np.array([0.06, 0.0, 0.0, -0.5, 0.0, 0.0])  # spring 30 N, damper −100 N: the sum would pull
    np.testing.assert_allclose(w.force(0.0, returning), [0.0, 0.0, 0.0])  # unilateral: it never pulls
    for state in ([0.04, 0.0, 0.0, 0.3, 0.0, 0.0], [-0.08, 0.0, 0.0, -0.3, 0.0, 0.0], np.zeros(6)):
        np.testing.assert_allclose(w.force(0.0, np.asarray(state)), np.zeros(3))  # within ρ; away (−x)
    assert w.limited_steps == 1


def test_a_bound_reaches_displacements_within_60_degrees_and_the_nearer_sample():
    w = _wall(0.05)
    at = math.radians(50.0)  # 50° from +x, 5° from the 45° direction (unbounded): +x still applies
    assert w.allowed_m(0.0, np.array([math.cos(at), math.sin(at), 0.0])) == 0.05
    at = math.radians(70.0)  # beyond 60° of +x: only the 45° and 90° directions apply
    assert w.allowed_m(0.0, np.array([math.cos(at), math.sin(at), 0.0])) == 1.0
    b = np.ones((3, 10))
    b[1, 0] = 0.02  # the bound at t = 0.1 s only
    w = DirectionalWall(wall_directions(), b, 0.1, K_W, B_W)
    x = np.array([1.0, 0.0, 0.0])
    assert w.allowed_m(0.05, x) == 0.02 and w.allowed_m(0.15, x) == 0.02  # either side of the sample
    assert w.allowed_m(0.25, x) == 1.0 and w.allowed_m(99.0, x) == 1.0  # past the path: the last sample


def test_the_admittance_pushed_into_a_wall_settles_where_the_springs_balance():
    """eq10 with a constant 12 N along +x (K_d = 100 N/m: 12 cm unbounded) and a wall at ρ = 5 cm:
    the free response until the wall, then rest at (F + K_w ρ)/(K_d + K_w) = 5.226 cm."""
    from sdlrun.choices import Discretisation
    from sdlrun.core.dynamics.admittance import AdmittanceFilter, AdmittanceGains

    gains = AdmittanceGains.from_diagonal(5.0, 50.0, 100.0)
    adm, free = (AdmittanceFilter(gains, 0.002, Discretisation.ZOH) for _ in range(2))
    w = _wall(0.05)
    f = np.array([12.0, 0.0, 0.0])
    peak = 0.0
    for k in range(5000):
        s_free = free.step(f).copy()
        s = adm.step(f + w.force(k * 0.002, adm.state))
        peak = max(peak, s[0])
        if s_free[0] < 0.05:
            np.testing.assert_allclose(s, s_free, atol=1e-12)
    assert s_free[0] == pytest.approx(0.12, abs=1e-4)
    assert adm.dx_m[0] == pytest.approx((12.0 + K_W * 0.05) / (100.0 + K_W), abs=1e-6)
    assert adm.dxdot_m_s[0] == pytest.approx(0.0, abs=1e-9)
    assert peak < 0.0535  # the approach overshoots the rest point (5.226 cm) by under 1.3 mm: well damped


def test_the_bounds_find_a_box_at_a_known_distance():
    """A wall across the base's +x in front of the arm, at a clearance c (the arm's least distance
    to it): the +x bound is c less the planner's 1 cm margin, within the 1 cm step and the distance
    the arm's links move beside the TCP (−2 cm); −x, ±y and ±z are free up to the 20 cm range."""
    from sdlrun.core.geometry.frames import transform
    from sdlrun.planning.scene import Box
    from sdlrun.planning.wall import compliance_bounds
    from sdlrun.robot.description import GripperSpec, build_robot_urdf
    from sdlrun.robot.model import ArmModel

    urdf = build_robot_urdf(GripperSpec(0.05, 0.5, 0.05))
    arm = ArmModel(urdf)
    q = np.array([0.0, -1.9, 1.9, -1.571, -1.571, 0.0])
    p, _ = arm.fk(q)
    half = (0.02, 0.4, 0.4)
    box = Box("wall", half, transform(np.eye(3), p + np.array([0.12 + half[0], 0.0, 0.0])))
    with BulletCollisionScene(urdf, [box], 0.01, 0.05) as scene:
        c = scene.clearance_m(np.vstack([q, q]), 0.01)
        b = compliance_bounds(scene, arm, q[None], wall_directions(), 0.2, 0.01)[0]
    assert 0.03 < c < 0.12
    assert c - 0.01 - 0.02 <= b[0] <= c - 0.01 + 1e-9, (c, b)
    assert b[4] == pytest.approx(0.2) and b[2] == pytest.approx(0.2) and b[6] == pytest.approx(0.2), b
    assert b[8] == pytest.approx(0.2) and b[9] == pytest.approx(0.2), b


_PROBE = """name: wall_probe
seed: 5
task: grasp
trials: {count: 1, object_position_range_m: [0.0, 0.0, 0.0], object_yaw_range_deg: 0.0}
object:
  distractors:   # a mapped rack 4 cm beside the transit, on the side the person pushes towards
    - {kind: box, size_m: [0.10, 0.08, 0.36], position_m: [0.42, -0.09], position_range_m: [0.0, 0.0],
       yaw_range_deg: 0.0, clearance_m: 0.0}
controller: {admittance: {M_d: 5.0, B_d: 50.0, K_d: 100.0}}
forces:
  - {direction: -y, magnitude_N: 12.0, phase: transit, start_s: 0.5, duration_s: 1.0, shape: ramp, ramp_s: 0.05}
output: {plots: none}
sim: {max_duration_s: 30.0}
"""


def test_the_wall_keeps_a_pushed_arm_off_a_mapped_rack(runner, tmp_path):
    """The same trial, one thing changed: without the wall the 12 N push (12 cm of yield at K_d =
    100 N/m) drives the arm into the rack and the trial ends in a protective stop naming it; with it
    the arm stops at the rack's bound, the trial goes on and the book is grasped."""
    import pandas as pd

    from sdlrun.cli import app

    cfg = tmp_path / "probe.yaml"
    cfg.write_text(_PROBE)
    rows = {}
    for on in (False, True):
        res = runner.invoke(app, ["simulate", str(cfg), "--quiet", "--out", str(tmp_path / str(on)), "--set",
                                  f"controller.virtual_wall.enabled={str(on).lower()}"])
        assert res.exit_code == 0, res.output
        rows[on] = pd.read_csv(tmp_path / str(on) / "metrics.csv").iloc[0]
    assert rows[False].outcome == "protective_stop" and "touching distractor0_box" in rows[False].reason
    assert "virtual_wall_s" not in rows[False] or math.isnan(rows[False].virtual_wall_s)  # off: no value
    assert rows[True].outcome == "success", rows[True].reason
    assert rows[True].virtual_wall_s > 0.1


def test_a_wall_too_stiff_for_the_control_rate_is_refused(runner):
    from sdlrun.cli import app
    from tests.conftest import ROOT

    res = runner.invoke(app, ["validate", str(ROOT / "configs" / "smoke" / "grasp.yaml"), "--set",
                              "controller.virtual_wall.enabled=true", "--set",
                              "controller.virtual_wall.stiffness_N_m=500000"])
    assert res.exit_code == 2
    assert ("controller.virtual_wall.stiffness_N_m: against the wall: admittance pole at 316.3 1/s on axis x is too "
            "fast for 500 Hz (|s|*T = 0.63 > 0.5): raise M_d or rate_hz") in res.output


def test_a_wall_step_beyond_its_range_is_refused(runner):
    from sdlrun.cli import app
    from tests.conftest import ROOT

    res = runner.invoke(app, ["validate", str(ROOT / "configs" / "smoke" / "grasp.yaml"), "--set",
                              "controller.virtual_wall.step_m=0.15", "--set", "controller.virtual_wall.range_m=0.1"])
    assert res.exit_code == 2
    assert ("controller.virtual_wall.step_m: step_m = 0.15 m exceeds range_m = 0.1 m (the bounds are searched in "
            "steps up to the range)") in res.output


def test_the_bounds_stop_short_of_the_shoulder_singularity():
    """The UR5e's shoulder singularity, in closed form: the wrist centre p₅ = p_tool0 − d₆ z_tool0
    (which moves with the TCP when the orientation is held) cannot come nearer the base axis than the
    shoulder offset d₄ (r = d₄: the two θ₁ branches meet; r < d₄: no IK solution). From the default
    observation pose (r₀ = 15.4 cm), along the horizontal line towards the axis, d* = r₀ − d₄ = 2.05 cm.
    With σ_floor = 0.02 the bound stops at the last 2.5 mm step whose closed-form σ_min(J) is above the
    floor, short of d*; without the floor the search walks past d* into poses with no IK solution."""
    from sdlrun.planning.singularity import SingularFloor
    from sdlrun.planning.wall import compliance_bounds
    from sdlrun.robot.description import GripperSpec, build_robot_urdf
    from sdlrun.robot.model import ArmModel
    from sdlrun.robot.ur5e import DH_D_M
    from sdlrun.robot.ur5e_ik import ik_tool0

    urdf = build_robot_urdf(GripperSpec(0.05, 0.5, 0.05))
    arm = ArmModel(urdf)
    q = np.array([0.13, -2.58, 2.39, -2.41, -1.94, 0.21])  # IK of camera.observe_eye_m's default
    p6, R6 = arm.fk(q, "tool0")
    p5 = p6 - DH_D_M[5] * R6[:, 2]
    r0 = float(np.hypot(p5[0], p5[1]))
    u = np.r_[-p5[:2] / r0, 0.0]
    d_star = r0 - DH_D_M[3]
    assert d_star == pytest.approx(0.0205, abs=5e-4)
    step = 0.0025

    def closed_form_sigma(d: float) -> float | None:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R6, p6 + u * d
        sols = ik_tool0(T, q[5])
        if not sols:
            return None
        near = min(sols, key=lambda s: np.linalg.norm(np.angle(np.exp(1j * (s - q)))))
        return float(np.linalg.svd(arm.jacobian(near), compute_uv=False)[-1])

    with BulletCollisionScene(urdf, [], 0.01, 0.05) as scene:
        b = compliance_bounds(scene, arm, q[None], u[None], 0.2, step, singular_floor=0.02)[0, 0]
        b_off = compliance_bounds(scene, arm, q[None], u[None], 0.2, step, singular_floor=0.0)[0, 0]
        b_03 = compliance_bounds(scene, arm, q[None], u[None], 0.2, step, singular_floor=0.03)[0, 0]
        scene.guard = SingularFloor(arm, 0.03)  # a plan's floor on the scene: both floors hold
        b_guarded = compliance_bounds(scene, arm, q[None], u[None], 0.2, step, singular_floor=0.02)[0, 0]
    assert b_guarded == b_03 < b
    assert 0.0 < b < d_star
    assert closed_form_sigma(b) >= 0.02
    s_next = closed_form_sigma(b + step)
    assert s_next is None or s_next < 0.02
    assert closed_form_sigma(d_star + step) is None  # beyond d*: out of reach with this orientation
    assert b_off > d_star


def test_the_planning_scene_rejects_states_near_a_singularity_with_a_floor():
    """planner.singular_floor: a state 1 mm from the UR5e's shoulder singularity (closed form: the
    wrist centre at r = d₄ + 1 mm, σ_min ≈ 0.013) is free of collisions, valid without a guard and
    invalid with a SingularFloor of 0.02 (reported as the guard); the observation pose itself
    (σ_min = 0.050) stays valid."""
    from sdlrun.planning.singularity import SingularFloor, plan_floor, smallest_singular_value
    from sdlrun.robot.description import GripperSpec, build_robot_urdf
    from sdlrun.robot.model import ArmModel
    from sdlrun.robot.ur5e import DH_D_M
    from sdlrun.robot.ur5e_ik import ik_tool0

    urdf = build_robot_urdf(GripperSpec(0.05, 0.5, 0.05))
    arm = ArmModel(urdf)
    q = np.array([0.13, -2.58, 2.39, -2.41, -1.94, 0.21])
    p6, R6 = arm.fk(q, "tool0")
    p5 = p6 - DH_D_M[5] * R6[:, 2]
    r0 = float(np.hypot(p5[0], p5[1]))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R6, p6 + np.r_[-p5[:2] / r0, 0.0] * (r0 - DH_D_M[3] - 0.001)
    q_near = min(ik_tool0(T, q[5]), key=lambda s: np.linalg.norm(np.angle(np.exp(1j * (s - q)))))
    assert 0.005 < smallest_singular_value(arm, q_near) < 0.02
    assert smallest_singular_value(arm, q) == pytest.approx(0.050, abs=0.001)
    with BulletCollisionScene(urdf, [], 0.01, 0.05) as scene:
        assert scene.valid(q_near) and scene.collisions(q_near) == []
        scene.guard = SingularFloor(arm, 0.02)
        assert not scene.valid(q_near)
        assert scene.collisions(q_near) == [("arm", "guard", 0.0)]
        assert scene.valid(q)
        scene.guard = plan_floor(arm, 0.03, q, q_near)  # a plan's floor never rejects its own ends
        assert scene.guard.floor == pytest.approx(smallest_singular_value(arm, q_near))
        assert scene.valid(q_near) and scene.valid(q)
    assert plan_floor(arm, 0.03, q, q).floor == 0.03


def test_the_report_settings_name_the_singularity_floor():
    """The report's Settings table shows the planner's singularity floor when it is on, and only then."""
    from types import SimpleNamespace

    from sdlrun.experiment.loader import load_experiment
    from sdlrun.reporting.sections import settings_lines

    for sets, shown in (([], "rrt_star (straight line first, σ_min ≥ 0.03) |"),
                        (["planner.singular_floor=0"], "rrt_star (straight line first) |")):
        exp = load_experiment(Path(__file__).resolve().parent.parent / "configs" / "bench_lab.yaml", sets)
        md = "\n".join(settings_lines([SimpleNamespace(exp=exp, metrics=[None] * 3, manifest={})], []))
        assert shown in md, md
