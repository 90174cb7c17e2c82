"""Every fixed choice is dispatched exhaustively: each enum member has its entry, unknown names raise."""

from __future__ import annotations

import numpy as np
import pytest

from sdlrun.choices import (
    Discretisation,
    Executor,
    FeatureDetector,
    Outcome,
    PlannerAlgorithm,
    PoseMethod,
    PulseShape,
    Task,
)
from sdlrun.core.dynamics.admittance import AdmittanceGains, discrete_matrices
from sdlrun.core.dynamics.forces import Pulse
from sdlrun.tasks.registry import TASKS, task_spec


def test_every_task_is_registered_and_importable():
    assert set(TASKS) == set(Task)
    for task in Task:
        assert callable(task_spec(task).run_trial())
    assert task_spec("grasp").plans and not task_spec("hold").plans
    with pytest.raises(ValueError, match="'push' is not a valid Task"):
        task_spec("push")


def test_planners_detectors_and_pose_methods_cover_their_enums():
    from ompl import geometric as og

    from sdlrun.planning.rrt import OMPL_PLANNERS
    from sdlrun.vision.features import _DETECTORS, make_detector
    from sdlrun.vision.pipeline import POSE_METHODS

    assert set(OMPL_PLANNERS) == set(PlannerAlgorithm) and all(hasattr(og, n) for n in OMPL_PLANNERS.values())
    assert set(_DETECTORS) == set(FeatureDetector) and set(POSE_METHODS) == set(PoseMethod)
    with pytest.raises(ValueError, match=r"unknown detector 'surf' \(sift, orb, asift\)"):
        make_detector("surf", 100)


def test_discretisations_and_pulse_shapes_refuse_unknown_names():
    g = AdmittanceGains.from_diagonal(5, 50, 100)
    for method in Discretisation:
        Ad, bd = discrete_matrices(g, 0.002, method)
        assert np.all(np.isfinite(Ad)) and np.all(np.isfinite(bd))
    with pytest.raises(ValueError, match="'euler' is not a valid Discretisation"):
        discrete_matrices(g, 0.002, "euler")
    for shape in PulseShape:
        assert Pulse(np.array([0.0, -1.0, 0.0]), 12.0, 0.0, 1.0, shape, 0.1).magnitude_at(0.5) > 0
    with pytest.raises(ValueError, match="'square' is not a valid PulseShape"):
        Pulse(np.array([0.0, -1.0, 0.0]), 12.0, 0.0, 1.0, "square", 0.1)


def test_unknown_executor_and_outcome_semantics(tmp_path):
    from sdlrun.campaign.executors import ExecutorUnavailable, run_trials

    with pytest.raises(ExecutorUnavailable, match=r"unknown executor 'dask' \(local, ray\)"):
        run_trials("{}", tmp_path, [0], "dask")
    assert {o for o in Outcome if o.completed} == {Outcome.SUCCESS, Outcome.OK}
    assert Executor("ray") is Executor.RAY and f"{Outcome.NO_DETECTION}" == "no_detection"
