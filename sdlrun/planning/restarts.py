"""Searches as the grasp runs them: the straight joint-space segment first when it is free, then up
to ``attempts`` OMPL searches (:func:`sdlrun.planning.rrt.plan`), each in a forked child.

Determinism: OMPL's RNG is process-global and takes a seed only before its first use, so
:func:`plan_isolated` runs each query in a forked child that seeds it from the trial seed. The fork
also isolates a crash inside OMPL and enforces a hard wall-clock limit (the time cap plus
``PLANNER_WALL_MARGIN_S``, a bound for a hung child only).
"""

from __future__ import annotations

import math
import multiprocessing as mp
import time
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from sdlrun.planning.rrt import (
    CLEARANCE_RESOLUTION_RAD,
    PLANNER_WALL_MARGIN_S,
    STRAIGHT_LINE,
    PlannerSettings,
    PlanResult,
    PlanStatus,
    _endpoint_problem,
    plan,
)

if TYPE_CHECKING:
    from sdlrun.planning.scene import CollisionScene

__all__ = ["plan_isolated", "plan_with_restarts", "straight_line"]


def straight_line(scene: CollisionScene, q_start: np.ndarray, q_goal: np.ndarray, lower: np.ndarray,
                  upper: np.ndarray, settings: PlannerSettings) -> PlanResult:
    """The straight joint-space segment, when it is free: checked like an OMPL motion (states every
    ``check_resolution_rad`` in L2, with the margin), then re-checked at ``recheck_resolution_rad``
    against the true-size obstacles. Solved, or ``no_solution`` (the caller then searches)."""
    t0 = time.perf_counter()
    checks0 = scene.checks
    res = _endpoint_problem(scene, q_start, q_goal, lower, upper, STRAIGHT_LINE)
    if res is None:
        res = PlanResult(PlanStatus.NO_SOLUTION, "the straight joint-space segment is blocked", STRAIGHT_LINE)
        n = max(1, int(math.ceil(float(np.linalg.norm(q_goal - q_start)) / settings.check_resolution_rad)))
        if all(scene.valid(q_start + (q_goal - q_start) * (i / n)) for i in range(1, n)):
            path = np.vstack([q_start, q_goal])
            with scene.exact():
                free = scene.first_invalid(path, settings.recheck_resolution_rad) is None
            if free:
                length = float(np.linalg.norm(q_goal - q_start))
                res = PlanResult(PlanStatus.SOLVED, "solved", STRAIGHT_LINE, path, iterations_to_first_solution=0,
                                 length_first_rad=length, length_raw_rad=length, length_rad=length, states=2,
                                 clearance_m=scene.clearance_m(path, CLEARANCE_RESOLUTION_RAD))
    res.planning_time_s = res.time_to_first_solution_s = time.perf_counter() - t0
    res.collision_checks = scene.checks - checks0
    res.checks_per_s = res.collision_checks / res.planning_time_s if res.planning_time_s > 0 else float("nan")
    return res


def _child(conn, scene, q_start, q_goal, lower, upper, settings, seed) -> None:
    try:
        conn.send(plan(scene, q_start, q_goal, lower, upper, settings, seed))
    except Exception as e:  # reported to the parent as a failed plan
        conn.send(PlanResult(PlanStatus.PLANNER_ERROR, f"planner raised {type(e).__name__}: {e}", settings.algorithm))
    finally:
        conn.close()


def plan_isolated(scene: CollisionScene, q_start: np.ndarray, q_goal: np.ndarray, lower: np.ndarray,
                  upper: np.ndarray, settings: PlannerSettings, seed: int) -> PlanResult:
    """:func:`plan` in a forked child (fresh, seeded OMPL RNG; crash and hang isolation)."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, scene, np.asarray(q_start, float), np.asarray(q_goal, float),
                                            np.asarray(lower, float), np.asarray(upper, float), settings, seed))
    proc.start()
    child.close()
    wall = settings.time_limit_s + PLANNER_WALL_MARGIN_S
    try:
        if parent.poll(wall):
            try:
                return parent.recv()
            except EOFError:
                pass
        else:
            proc.kill()
            return PlanResult(PlanStatus.PLANNER_ERROR, f"planner exceeded {wall:g} s wall time and was killed",
                              settings.algorithm)
    finally:
        proc.join(5.0)
        parent.close()
    return PlanResult(PlanStatus.PLANNER_ERROR, f"planner process died (exit code {proc.exitcode})", settings.algorithm)


def plan_with_restarts(scene: CollisionScene, q_start: np.ndarray, q_goal: np.ndarray, *, lower: np.ndarray,
                       upper: np.ndarray, settings: PlannerSettings, seed: int, attempts: int = 1) -> PlanResult:
    """The straight segment when it is free (``straight_line_first``), else up to ``attempts``
    isolated searches, each with ``time_limit_s / attempts``; the k-th (k ≥ 1) is
    seeded with SeedSequence([seed, k]). A search that found no solution restarts from a fresh tree:
    RRT*'s failures on these scenes are trees trapped behind the holder (the same problem solves with
    another seed in tens of iterations), not infeasible problems. A start or goal in collision or
    out of bounds is not retried. ``planning_time_s`` and ``time_to_first_solution_s`` include the
    time spent by earlier attempts."""
    spent = 0.0
    if settings.straight_line_first:
        line = straight_line(scene, np.asarray(q_start, float), np.asarray(q_goal, float), np.asarray(lower, float),
                             np.asarray(upper, float), settings)
        if not line.status.retryable:  # solved, or an endpoint no search can fix
            return line
        spent = line.planning_time_s
    per = replace(settings, time_limit_s=settings.time_limit_s / max(1, attempts))
    res = PlanResult(PlanStatus.NOT_RUN, "no attempt", settings.algorithm)
    for k in range(max(1, attempts)):
        s_k = seed if k == 0 else int(np.random.SeedSequence([seed, k]).generate_state(1)[0])
        res = plan_isolated(scene, q_start, q_goal, lower, upper, per, s_k)
        res.attempts = k + 1
        res.time_to_first_solution_s += spent
        if math.isfinite(res.planning_time_s):
            spent += res.planning_time_s
        res.planning_time_s = spent
        if not res.status.retryable:  # solved, or a start/goal that no other seed can fix
            break
    return res
