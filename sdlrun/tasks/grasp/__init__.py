"""``task: grasp`` as typed stages: :mod:`.setup` (the scene and the arm's start), :mod:`.look` (the
eye-in-hand frame, detection, retry viewpoints), :mod:`.targets` (grasp candidates from the detection,
IK), :mod:`.plan` (RRT* through OMPL), :mod:`.monitor` (push, release, resume or replan, contact),
:mod:`.record` and :mod:`.outputs` (the typed record and the trial's files), :mod:`.trial` (the trial).

Its import rules are those of :mod:`sdlrun.tasks`.
"""
