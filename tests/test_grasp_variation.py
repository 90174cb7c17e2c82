"""Grasping beyond the nominal scene (issue 11): a look that fails, a yawed book, contact where it is
expected and a collision where it is not, the hard benchmark's smoke."""

from __future__ import annotations

import json

import pandas as pd

from sdlrun.cli import app
from tests.conftest import ROOT

SMOKE = str(ROOT / "configs" / "smoke" / "grasp.yaml")
FIXED = ("trials.object_position_range_m=[0,0,0]", "trials.object_yaw_range_deg=0", "output.plots=none")
# A panel (known to the robot) between the first viewpoint and the cover: it hides the cover from the
# first look and from the first retry viewpoint (also on the +y side); the second retry sees past it.
PANEL = "object.distractors=[{kind: box, size_m: [0.02, 0.13, 0.26], position_m: [0.42, 0.045], clearance_m: 0.0}]"
# A box in the transit's straight path, on the side away from the camera's line of sight.
UNKNOWN_BOX = ("object.distractors=[{kind: box, size_m: [0.06, 0.10, 0.32], position_m: [0.42, 0.14], "
               "clearance_m: 0.0, known: %s}]")


def simulate(runner, out, *sets, config=SMOKE):
    args = ["simulate", config, "--out", str(out), "--quiet"]
    for s in sets:
        args += ["--set", s]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    return pd.read_csv(out / "metrics.csv")


def test_an_occluded_first_view_is_recovered_from_a_retry_viewpoint(runner, tmp_path):
    m = simulate(runner, tmp_path / "r", PANEL, *FIXED)
    row = m.iloc[0]
    assert row.outcome == "success", row.reason
    assert row.looks == 3 and row.distractors == 1
    vision = json.loads((tmp_path / "r" / "trials" / "0000" / "vision.json").read_text())
    assert vision["look"] == 3 and len(vision["failed_looks"]) == 2
    assert all("too few" in r for r in vision["failed_looks"]), vision["failed_looks"]
    assert row.pose_error_cm < 1.0


def test_an_observation_pose_out_of_reach_starts_the_trial_at_the_first_reachable_viewpoint(runner, tmp_path):
    """The configured observation pose 2 m away (no IK solution): the arm starts at the first retry
    viewpoint instead of the trial ending as ik_failed; the skipped pose is the first failed look."""
    m = simulate(runner, tmp_path / "r", "camera.observe_eye_m=[2.0, 0.0, 0.5]", *FIXED)
    row = m.iloc[0]
    assert row.outcome == "success", row.reason
    assert row.looks == 2
    vision = json.loads((tmp_path / "r" / "trials" / "0000" / "vision.json").read_text())
    assert vision["look"] == 2
    assert vision["failed_looks"] == [vision["failed_looks"][0]]
    assert vision["failed_looks"][0].startswith("look 1: viewpoint out of reach (observation pose: no IK solution")
    # every viewpoint out of reach: ik_failed, with each one's reason
    m = simulate(runner, tmp_path / "none", "camera.observe_eye_m=[2.0, 0.0, 0.5]", "vision.retry_viewpoints=[]",
                 *FIXED)
    assert m.iloc[0].outcome == "ik_failed"
    assert m.iloc[0].reason.startswith("look 1: viewpoint out of reach (observation pose: no IK solution")


def test_a_30_degree_yawed_book_is_grasped_square_to_its_cover(runner, tmp_path):
    m = simulate(runner, tmp_path / "r", "object.yaw_deg=30", *FIXED)
    row = m.iloc[0]
    assert row.outcome == "success", row.reason
    assert row.looks == 1 and row.finger_axis_error_deg < 2.0


def test_contact_during_descent_and_close_is_expected_not_a_protective_stop(runner, tmp_path):
    # 45 mm below the top edge the gripper's palm (34 mm above the TCP) meets the book first: the
    # descent stops on contact, the fingers close there, and the book is lifted
    m = simulate(runner, tmp_path / "r", "grasp.depth_m=0.045", "forces=[]", *FIXED)
    row = m.iloc[0]
    assert row.outcome == "success", row.reason
    assert 0.0 < row.contact_above_grasp_mm < 30.0


def test_a_collision_with_an_unknown_box_in_transit_is_a_protective_stop(runner, tmp_path):
    m = simulate(runner, tmp_path / "r", UNKNOWN_BOX % "false", "forces=[]", *FIXED)
    row = m.iloc[0]
    assert row.outcome == "protective_stop"
    assert row.reason.startswith("measured force ") and row.reason.endswith(
        " (transit); touching distractor0_box (not in the map)"), row.reason  # what it ran into, named
    # the same box, in the robot's map: the planner goes around it
    m = simulate(runner, tmp_path / "k", UNKNOWN_BOX % "true", "forces=[]", *FIXED)
    assert m.iloc[0].outcome == "success", m.iloc[0].reason
    assert m.iloc[0].planner == "rrt_star"


def test_bench_hard_smoke_draws_every_variation_per_trial(runner, tmp_path):
    m = simulate(runner, tmp_path / "r", "trials.count=2", "output.plots=none",
                 config=str(ROOT / "configs" / "bench_hard.yaml"))
    assert len(m) == 2 and m.outcome.notna().all()
    assert set(m.distractors) <= {1, 2}
    assert m.force0_magnitude_N.between(8.0, 15.0).all() and m.force0_start_s.between(0.2, 1.8).all()
    assert m.force0_azimuth_deg.nunique() == 2  # a direction drawn per trial
    simulate(runner, tmp_path / "again", "trials.count=2", "output.plots=none",
             config=str(ROOT / "configs" / "bench_hard.yaml"))
    assert (tmp_path / "r" / "metrics.csv").read_bytes() == (tmp_path / "again" / "metrics.csv").read_bytes()


def test_a_grasp_trial_stops_at_sim_max_duration_s(runner, tmp_path):
    m = simulate(runner, tmp_path / "r", "sim.max_duration_s=3", "forces=[]", *FIXED)
    row = m.iloc[0]
    assert row.outcome == "grasp_failed" and row.reason.startswith("out of simulated time: sim.max_duration_s = 3 s")
    assert row.steps <= 3 * 500


def test_the_wall_clock_guard_ends_a_trial_as_a_timeout_error(runner, tmp_path):
    args = ["simulate", SMOKE, "--out", str(tmp_path / "t"), "--quiet", "--set", "sim.trial_timeout_s=0.001"]
    for s in FIXED:
        args += ["--set", s]
    res = runner.invoke(app, args)
    assert res.exit_code == 1  # outcome error: the run says so
    m = pd.read_csv(tmp_path / "t" / "metrics.csv")
    assert m.outcome[0] == "error" and m.reason[0].startswith("timeout: the trial's wall clock passed "
                                                              "sim.trial_timeout_s = 0.001 s")
