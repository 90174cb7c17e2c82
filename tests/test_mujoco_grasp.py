"""The grasp scene in MuJoCo (issue 25, part 3): the same bodies as in PyBullet, a book that rests
where PyBullet rests it, an eye-in-hand frame the detector reads as well, and the smoke grasp held."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from sdlrun.cli import app
from tests.conftest import ROOT, report_markdown

pytest.importorskip("mujoco")


def _skip_without_rendering():
    from sdlrun.sim.mujoco.importer import rendering_problem

    why = rendering_problem()
    if why:  # no EGL here: say so (make test prints the reason: -ra)
        pytest.skip(why)

SMOKE = str(ROOT / "configs" / "smoke" / "grasp.yaml")


def _trial(engine: str):
    """A smoke grasp trial's world after its setup (book in its holder, arm at the observation pose)."""
    from sdlrun.experiment.loader import load_experiment
    from sdlrun.experiment.settings.sim import world_spec
    from sdlrun.sim.engines import open_world
    from sdlrun.tasks.grasp.trial import GraspTrial

    exp = load_experiment(SMOKE, [f"sim.engine={engine}"])
    world = open_world(world_spec(exp))
    trial = GraspTrial(exp, 5, world)
    return exp, world, trial, trial.setup()


@pytest.fixture(scope="module")
def both():
    _skip_without_rendering()
    out = {e: _trial(e) for e in ("pybullet", "mujoco")}
    yield out
    for _, world, _, _ in out.values():
        world.close()


def test_the_book_rests_in_its_holder_alike_in_both_engines(both):
    """The book was placed 0.5 mm above the holder plate and settled with the arm: it stands upright
    on the plate in both engines, within a millimetre and a tenth of a degree of each other."""
    from sdlrun.core.geometry.frames import geodesic_angle_rad

    poses = {e: scene.T_B_book0 for e, (_, _, _, scene) in both.items()}
    np.testing.assert_allclose(poses["mujoco"][:3, 3], poses["pybullet"][:3, 3], atol=1e-3)
    assert np.degrees(geodesic_angle_rad(poses["mujoco"][:3, :3], poses["pybullet"][:3, :3])) < 0.1
    assert abs(poses["mujoco"][2, 2]) > 0.9999  # upright


def test_the_eye_in_hand_frame_is_detected_where_the_truth_puts_the_cover(both):
    """Each engine's own rendering of its own scene: the detected cover within 3 mm and 1 degree of
    the simulator's truth, and the two frames' depth at the image centre within 2 mm."""
    from sdlrun.tasks.grasp.look import observe

    depth = {}
    for engine, (_, _, trial, scene) in both.items():
        obs, look, why = observe(trial, scene)
        assert obs is not None, f"{engine}: {why}"
        assert look.pose_error_cm < 0.3 and look.rot_error_deg < 1.0, engine
        h, w = obs.frame.depth_m.shape
        depth[engine] = float(np.nanmedian(obs.frame.depth_m[h // 2 - 5:h // 2 + 5, w // 2 - 5:w // 2 + 5]))
    assert depth["mujoco"] == pytest.approx(depth["pybullet"], abs=2e-3)


def test_the_mujoco_scene_names_what_the_robot_touches():
    """A box added after the world was built is compiled in before the next read, keeps its handle,
    and is named when it is placed around the tool (a world of its own: the shared one stays as set up)."""
    _skip_without_rendering()
    _, world, _, _ = _trial("mujoco")
    p, R = world.tcp_pose_base()
    T_W = world.T_W_B.copy()
    T_W[:3, 3] = world.T_W_B[:3, :3] @ p + world.T_W_B[:3, 3]
    box = world.add_box((0.05, 0.05, 0.05), T_W, name="intruder")
    assert world.body_pose_world(box)[:3, 3] == pytest.approx(T_W[:3, 3])
    world.step()
    assert "intruder" in world.touching()
    world.close()


_GRASP = ["simulate", SMOKE, "--trials", "2", "--quiet", "--set", "output.plots=none"]


@pytest.fixture(scope="module")
def grasp_runs(tmp_path_factory):
    """The smoke grasp, 2 trials, in each engine."""
    from typer.testing import CliRunner

    _skip_without_rendering()
    base = tmp_path_factory.mktemp("grasp_engines")
    for engine in ("pybullet", "mujoco"):
        res = CliRunner().invoke(app, [*_GRASP, "--set", f"sim.engine={engine}", "--out", str(base / engine)])
        assert res.exit_code == 0, res.output
    return base


def test_smoke_grasp_in_mujoco_lifts_the_book_and_is_the_same_in_a_pool(grasp_runs, runner, tmp_path):
    m = pd.read_csv(grasp_runs / "mujoco" / "metrics.csv")
    assert (m.outcome == "success").all(), m.reason.tolist()
    assert (m.book_lift_cm > 9.0).all()  # 10 cm lifted: the book does not creep out of the fingers
    assert (m.finger_contacts_left > 0).all() and (m.finger_contacts_right > 0).all()
    assert (m.max_deviation_cm > 5.0).all() and (m.recovered_deviation_cm < 0.5).all()
    res = runner.invoke(app, [*_GRASP, "--set", "sim.engine=mujoco", "--workers", "2", "--out", str(tmp_path / "pool")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "pool" / "metrics.csv").read_bytes() == (grasp_runs / "mujoco" / "metrics.csv").read_bytes()


def test_a_report_shows_table_i_and_the_outcomes_per_engine_with_differences_flagged(grasp_runs, runner, tmp_path):
    md = report_markdown(runner, [grasp_runs / "pybullet", grasp_runs / "mujoco"], tmp_path / "rep")
    settings = md.split("## Settings")[1].split("\n## ")[0]
    assert "simulated (pybullet " in settings and "simulated (mujoco " in settings  # the source column
    assert "| smoke_grasp (pybullet) | 2 | 2 |" in md and "| smoke_grasp (mujoco) | 2 | 2 |" in md  # never pooled
    # each table once: the per-engine Table I is the side-by-side one, not printed before it as well
    assert "## Table I: vision and grasping (sim.engine" not in md and md.count("## Table I by engine") == 1
    assert "## Table II: compliant interaction" not in md and md.count("## Table II by engine") == 1
    section = md.split("## Table I by engine")[1].split("\n## ")[0]
    assert "differs at 95 %? (mujoco vs pybullet)" in section
    # 2/2 in each engine: the Wilson intervals are the same, so no difference is flagged
    assert "| Grasping success rate | % | 100 % (2/2; Wilson 95 %: 34.2–100 %) | 100 % (2/2; Wilson 95 %: " \
           "34.2–100 %) | no (+0.0 %) |" in section


def test_the_difference_flag_follows_the_intervals():
    from sdlrun.reporting.engines import _difference, interval_95
    from sdlrun.reporting.tables import Row

    def success(k, n):
        return Row("table1", "grasp_success_pct", "", "%", mean=100.0 * k / n, n=n)

    assert _difference(success(200, 200), success(180, 200)) == "**differs** (-10.0 %)"  # 98.1–100 vs 85.1–93.4
    assert _difference(success(200, 200), success(196, 200)) == "no (-2.0 %)"  # 95.0–99.2 overlaps 98.1–100
    lo, hi = interval_95(Row("table2", "max_deviation_cm", "", "cm", mean=10.0, std=1.0, n=100))
    assert (lo, hi) == pytest.approx((10.0 - 0.1959964, 10.0 + 0.1959964))
    assert interval_95(Row("table2", "max_deviation_cm", "", "cm", mean=10.0, std=float("nan"), n=1)) is None


@pytest.mark.parametrize("stiffness", [1000.0, 5000.0])
def test_the_mujoco_surface_presses_with_its_stiffness(runner, tmp_path, stiffness):
    """task: contact in MuJoCo: the steady normal force the engine reports is the closed form's
    K_e K_d/(K_e + K_d) · depth within 0.05 % (the solref mapping of sim/mujoco/surface.py), and only
    the probe touches the surface."""
    res = runner.invoke(app, ["simulate", str(ROOT / "configs" / "contact.yaml"), "--out", str(tmp_path / "c"),
                              "--quiet", "--set", "sim.engine=mujoco", "--set", "output.plots=none",
                              "--set", f"contact.stiffness_N_m={stiffness}"])
    assert res.exit_code == 0, res.output
    row = pd.read_csv(tmp_path / "c" / "metrics.csv").iloc[0]
    assert row.outcome == "ok", row.reason
    assert abs(row.contact_force_error_pct) < 0.05
    assert row.contact_force_N == pytest.approx(row.contact_force_closed_form_N, rel=5e-4)


def test_only_the_probe_touches_the_mujoco_surface():
    from sdlrun.experiment.loader import load_experiment
    from sdlrun.experiment.settings.sim import world_spec
    from sdlrun.sim.engines import open_world
    from sdlrun.sim.spec import SurfaceSpec

    exp = load_experiment(str(ROOT / "configs" / "contact.yaml"), ["sim.engine=mujoco"])
    with open_world(world_spec(exp)) as world:
        p, _ = world.tcp_pose_base()
        # a wall through the TCP: the probe (at the TCP) and the fingers (beside it) are both in it
        world.add_surface(SurfaceSpec(tuple(p + [0.0, 0.0, 0.005]), (0.0, 0.0, 1.0), 5000.0, 10.0, 0.5))
        world.step()
        assert world.touching() == ["surface"]
        assert world.surface_force_N() > 0.0
        m, d = world.model, world.data
        touching = {m.geom(int(g)).name or m.body(int(m.geom_bodyid[g])).name
                    for c in d.contact[: d.ncon] for g in (c.geom1, c.geom2)}
        assert touching == {"probe", "surface"}


def test_without_an_opengl_platform_a_mujoco_grasp_run_is_refused_in_one_line(runner, tmp_path, monkeypatch):
    """A MuJoCo renderer without OpenGL aborts its process: simulate probes it first (in a child)."""
    from sdlrun.sim.mujoco.importer import rendering_problem

    monkeypatch.setenv("MUJOCO_GL", "osmesa")  # not installed on these machines
    rendering_problem.cache_clear()
    try:
        res = runner.invoke(app, ["simulate", SMOKE, "--out", str(tmp_path / "o"), "--sweep",
                                  "sim.engine=pybullet,mujoco"])
    finally:
        rendering_problem.cache_clear()
    assert res.exit_code == 2, res.output
    assert res.output.startswith("sim.engine: mujoco: MuJoCo cannot render here (MUJOCO_GL=osmesa)")
    assert not (tmp_path / "o").exists()
