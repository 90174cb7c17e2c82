"""planner.compare (every listed OMPL planner on every planning problem, one planner.log), the path
clearance, and the lab workcell's geometry (shelf compartment, docking error)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sdlrun.api import report, simulate
from sdlrun.core.geometry.frames import transform
from sdlrun.core.geometry.grasp import HolderGeometry, ShelfGeometry, holder_boxes, shelf_boxes
from sdlrun.experiment.loader import ConfigError, experiment_from
from sdlrun.experiment.settings import defaults
from sdlrun.experiment.settings.sim import gripper_spec
from sdlrun.planning.scene import Box
from sdlrun.robot.description import build_robot_urdf
from sdlrun.sim.bullet.planning_scene import BulletCollisionScene

ROOT = Path(__file__).resolve().parent.parent
COMPARE = ["rrt_star", "rrt_connect", "bit_star"]


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "run"
    simulate(config=ROOT / "configs/smoke/grasp.yaml", overrides=[f"planner.compare=[{','.join(COMPARE)}]",
             "output.plots=none"],
             out=out)
    return out


def test_every_listed_planner_runs_on_every_problem_and_planner_arena_reads_them(compared, tmp_path):
    import sqlite3

    from ompl._benchmark_statistics import readBenchmarkLog

    t = pd.read_csv(compared / "planners.csv")
    m = pd.read_csv(compared / "metrics.csv").iloc[0]
    assert list(t.planner) == COMPARE * int(m.plans)  # each problem, each planner, in order
    assert t.solved.all() and (t.clearance_m > 0).all() and (t.clearance_m < 0.5).all()
    db = tmp_path / "planner.db"
    readBenchmarkLog(str(db), [str(compared / "planner.log")], False)
    with sqlite3.connect(db) as c:
        names = {r[0] for r in c.execute("SELECT name FROM plannerConfigs")}
        runs = c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert {"geometric_RRTstar", "geometric_RRTConnect", "geometric_BITstar"} <= names
    assert runs == len(t) + int(m.plans)  # the compare runs and the executed plans


def test_the_report_has_a_planner_table(compared, tmp_path):
    md = (report(run_dirs=[compared], out=tmp_path / "rep").out / "report.md").read_text()
    assert "## Planners compared: smoke_grasp" in md
    rows = [line for line in md.splitlines() if line.startswith(("| rrt_star |", "| rrt_connect |", "| bit_star |"))]
    assert len(rows) == 3 and all("| 1/1 |" in r for r in rows)


def test_a_planner_listed_twice_is_refused():
    with pytest.raises(ConfigError, match="rrt_star is listed twice"):
        experiment_from(ROOT / "configs/smoke/grasp.yaml", ["planner.compare=[rrt_star,bit_star,rrt_star]"])


def test_clearance_is_the_distance_to_the_nearest_box():
    """One box 0.3 m in front of a configuration: the clearance of a path that stays put equals
    pybullet's distance, and moving the box nearer by 5 cm lowers it by 5 cm."""
    exp = defaults()
    urdf = build_robot_urdf(gripper_spec(exp))
    q = np.array([0.0, -1.9, 1.9, -1.571, -1.571, 0.0])
    path = np.array([q, q])
    from sdlrun.robot.model import ArmModel

    p_tcp, _ = ArmModel(urdf).fk(q)
    far = []
    for gap in (0.20, 0.15):  # a wide wall beyond the robot's farthest point along +x
        x = p_tcp[0] + 0.12 + gap
        with BulletCollisionScene(urdf, [Box("wall", (0.01, 1.0, 1.0), transform(np.eye(3), [x, 0.0, 0.3]))]) as s:
            far.append(s.clearance_m(path, 0.05))
    assert 0.0 < far[1] < far[0] < 0.5
    assert far[0] - far[1] == pytest.approx(0.05, abs=1e-4)


def test_the_shelf_encloses_the_holder_and_leaves_the_front_open():
    size = (0.03, 0.15, 0.21)
    s = ShelfGeometry(side_gap_m=0.1, back_gap_m=0.03, board_clearance_m=0.4, depth_m=0.2, thickness_m=0.02)
    boxes = {n: (h, c) for n, h, c in shelf_boxes(size, s)}
    holder_half_y = max(h[1] for _, h, _ in holder_boxes(size))
    (h, c) = boxes["shelf_left"]
    assert c[1] - h[1] == pytest.approx(holder_half_y + 0.1)  # the inner face, side_gap beyond the holder
    assert boxes["shelf_right"][1][1] == pytest.approx(-c[1])
    hb, cb = boxes["shelf_board"]
    g = HolderGeometry()
    assert cb[2] - hb[2] == pytest.approx(g.plate_thickness_m + 0.21 + 0.4)  # underside above the book's top
    hk, ck = boxes["shelf_back"]
    back_inner = ck[0] - hk[0]
    assert back_inner == pytest.approx(0.015 + g.clearance_m + g.wall_thickness_m + 0.03)
    assert c[0] - h[0] == pytest.approx(back_inner - 0.2)  # open towards the robot, depth_m deep


def test_a_workcell_trial_is_seeded_and_docking_moves_the_bench(tmp_path):
    """The docking error moves the book (vision finds it where it is): two seeds, different
    true poses; the same seed twice, the same scene.json and metrics."""
    over = ["trials.docking_error_m=[0.02,0.02]", "trials.docking_error_deg=3", "output.plots=none",
            "object.shelf={}", "trials.count=2"]
    a = simulate(config=ROOT / "configs/smoke/grasp.yaml", overrides=over, out=tmp_path / "a")
    b = simulate(config=ROOT / "configs/smoke/grasp.yaml", overrides=over, out=tmp_path / "b")
    assert (tmp_path / "a/metrics.csv").read_bytes() == (tmp_path / "b/metrics.csv").read_bytes()
    import json

    scenes = [json.loads((tmp_path / f"a/trials/000{t}/scene.json").read_text())["boxes"] for t in (0, 1)]
    names = {b["name"] for b in scenes[0]}
    assert {"shelf_left", "shelf_right", "shelf_back", "shelf_board", "book"} <= names
    books = [np.asarray(next(x for x in s if x["name"] == "book")["T_base"]) for s in scenes]
    assert np.linalg.norm(books[0][:3, 3] - books[1][:3, 3]) > 1e-3
    assert (a.metrics.outcome == "success").all(), a.metrics.reason.tolist()
    assert b.metrics.pose_error_cm.max() < 1.0
