"""The human-effort study after a run: the operator's hand (:mod:`.hand`, a minimum-jerk reach),
what a pull cost it (:mod:`.measures`), and the study over controllers, hands and baseline
dampings (:mod:`.study`). Entry point: :func:`run_effort_study`."""

from sdlrun.tasks.effort.study import run_effort_study

__all__ = ["run_effort_study"]
