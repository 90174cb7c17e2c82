"""The task registry: what each :class:`~sdlrun.choices.Task` runs and what its trials produce.

Campaigns, the runner and the report ask the registry (``task_spec(exp.task).plans``) instead of
comparing task names. A trial function is imported on first use, so the registry itself is cheap.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass

from sdlrun.choices import Task

__all__ = ["TASKS", "TaskSpec", "task_spec"]


@dataclass(frozen=True)
class TaskSpec:
    """One task: its trial function ``module:function`` (``(exp, trial, seed, trial_dir, plots) -> TrialResult``)
    and what its trials produce."""

    task: Task
    trial_function: str
    plans: bool  #: trials plan motions (``planner.log``, plan statistics)
    grasps: bool  #: trials attempt a grasp (grasp success in Table I, 3-D tool paths)
    maps_stability: bool = False  #: trials carry the analytic and simulated stability verdicts (stability.csv)
    interaction_metrics: bool = True  #: trials score the Table II interaction metrics

    def run_trial(self) -> Callable:
        module, _, name = self.trial_function.partition(":")
        return getattr(importlib.import_module(module), name)


TASKS: dict[Task, TaskSpec] = {
    Task.HOLD: TaskSpec(Task.HOLD, "sdlrun.tasks.hold:run_hold_trial", plans=False, grasps=False),
    Task.GRASP: TaskSpec(Task.GRASP, "sdlrun.tasks.grasp.trial:run_grasp_trial", plans=True, grasps=True),
    Task.CONTACT: TaskSpec(Task.CONTACT, "sdlrun.tasks.contact:run_contact_trial", plans=False, grasps=False,
                           maps_stability=True, interaction_metrics=False),
}


def task_spec(task: Task | str) -> TaskSpec:
    """The registry entry of a task (an unknown name raises ValueError)."""
    return TASKS[Task(task)]
