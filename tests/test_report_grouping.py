"""The report compares like with like: trials pooled only within one configuration, sensing compared
only where nothing else differs, Table I split by the grasp runs' sensing."""

from __future__ import annotations

from types import SimpleNamespace

from sdlrun.experiment.loader import load_experiment
from sdlrun.reporting.grouping import config_key, group_runs, sensing_families, table1_splits
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "hold_step.yaml"
GRASP = ROOT / "configs" / "smoke" / "grasp.yaml"


def _run(path, *sets):
    return SimpleNamespace(exp=load_experiment(path, list(sets)), recorded_dir=None)


def test_same_name_other_gains_are_never_pooled_and_are_labelled_by_what_differs():
    a, b, c = _run(HOLD), _run(HOLD, "controller.admittance.M_d=2"), _run(HOLD, "seed=99", "trials.count=7")
    groups = group_runs([a, b, c])
    assert [len(g.runs) for g in groups] == [2, 1]  # seed and trial count do not split a configuration
    assert groups[0].label == "hold_step (controller.admittance.M_d=5.0)"
    assert groups[1].label == "hold_step (controller.admittance.M_d=2.0)"
    assert config_key(a.exp) == config_key(c.exp) != config_key(b.exp)


def test_sensing_is_compared_only_when_nothing_else_differs():
    ideal, ur5e = _run(HOLD), _run(HOLD, "sensor.profile=ur5e_builtin")
    other_push = _run(HOLD, "sensor.profile=ur5e_builtin", "forces.0.magnitude_N=18")
    groups = group_runs([ideal, ur5e, other_push])
    families = sensing_families(groups)
    assert len(families) == 1 and [g.sensing for g in families[0]] == ["F/T ideal, depth ideal",
                                                                        "F/T ur5e_builtin, depth ideal"]
    assert groups[0].label == "hold_step (F/T ideal, depth ideal, forces.0.magnitude_N=12.0)"
    assert groups[2].label == "hold_step (F/T ur5e_builtin, depth ideal, forces.0.magnitude_N=18.0)"
    assert sensing_families(group_runs([ideal, other_push])) == []  # another push: not sensing alone


def test_table1_is_split_by_the_grasp_runs_sensing_with_the_matching_vision_runs():
    g_ideal, g_hw = _run(GRASP), _run(GRASP, "sensor.profile=ur5e_builtin", "camera.depth.profile=realsense_d435")
    v_ideal = _run(ROOT / "configs" / "smoke" / "vision.yaml")
    assert table1_splits([g_ideal, _run(GRASP, "seed=3")], [v_ideal])[0][0] == "all"
    splits = table1_splits([g_ideal, g_hw], [v_ideal])
    assert [label for label, _, _ in splits] == ["F/T ideal, depth ideal", "F/T ur5e_builtin, depth realsense_d435"]
    assert splits[0][2] == [v_ideal] and splits[1][2] == []  # the rendered vision run had an ideal depth camera
