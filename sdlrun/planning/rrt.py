"""Joint-space RRT* (or RRTConnect) through the OMPL 2.x Python bindings.

Problem: the six UR5e joints within ``[lower, upper]`` (rad) narrowed to ``joint_window_rad`` beyond
the box spanned by start and goal (the UR5e's ±2π joints make the full space 2⁵ times larger than
any sensible path needs), validity from
:class:`~sdlrun.planning.scene.CollisionScene`, path-length objective. OMPL's motion checker
samples straight segments every ``check_resolution_rad`` (L2); OMPL takes that resolution as a
*fraction* of the space's maximum extent, so it is divided by ``getMaximumExtent()``.

Termination is by *iteration count* (evaluations of the termination condition, one per planner
iteration): at most ``max_iterations`` to find a solution, then RRT* refines it for
``refine_iterations`` more, so a seeded plan is reproducible whatever the machine's load; the
wall-clock ``time_limit_s`` is only a cap (``hit_time_limit`` records that it ended the search,
which makes that plan load-dependent). RRT* posts its solution only when ``solve`` returns, so the
time to first solution is read inside the termination condition, at the first iteration where the
planner's best cost becomes finite.
RRTConnect stops at its first solution. After optional simplification every returned
path is re-checked at ``recheck_resolution_rad`` (max-norm) against the true-size obstacles; a path that fails
ends with status ``recheck_failed``. Every ending is a typed :class:`PlanStatus`.

Determinism: OMPL's RNG is process-global and takes a seed only before its first use, so
:func:`sdlrun.planning.restarts.plan_isolated` runs each query in a forked child that seeds it.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING

import numpy as np

from sdlrun.choices import PlannerAlgorithm

if TYPE_CHECKING:
    from sdlrun.planning.scene import CollisionScene

#: the forked planner is killed this long after its own time limit (a hang or a crash inside OMPL)
PLANNER_WALL_MARGIN_S = 30.0
#: the spacing (max-norm, rad) of the states at which a returned path's clearance is measured
CLEARANCE_RESOLUTION_RAD = 0.05
#: the planner name of a plan that is the straight joint-space segment (no search was needed)
STRAIGHT_LINE = "straight_line"
#: OMPL's class (``ompl.geometric``) for each algorithm
OMPL_PLANNERS: dict[PlannerAlgorithm, str] = {PlannerAlgorithm.RRT_STAR: "RRTstar",
                                              PlannerAlgorithm.RRT_CONNECT: "RRTConnect",
                                              PlannerAlgorithm.BIT_STAR: "BITstar",
                                              PlannerAlgorithm.INFORMED_RRT_STAR: "InformedRRTstar"}
#: the asymptotically optimal planners: after the first solution they refine for ``refine_iterations``
#: (PRM* is not offered: its roadmap thread calls the Python termination condition from C++ without
#: the GIL being free, and the search never ends; measured: killed at the wall-clock guard.)
ANYTIME = frozenset({PlannerAlgorithm.RRT_STAR, PlannerAlgorithm.BIT_STAR, PlannerAlgorithm.INFORMED_RRT_STAR})


class PlanStatus(StrEnum):
    """Why a plan ended; :attr:`retryable` says whether a fresh seeded search may do better."""

    SOLVED = "solved"
    NOT_RUN = "not_run"
    START_INVALID = "start_invalid"  #: start out of bounds or in collision
    GOAL_INVALID = "goal_invalid"  #: goal out of bounds or in collision
    NO_SOLUTION = "no_solution"  #: the iteration budget ended without a solution
    TIME_LIMIT = "time_limit"  #: the wall-clock cap ended the search without a solution
    RECHECK_FAILED = "recheck_failed"  #: the returned path failed the fine re-check
    PLANNER_ERROR = "planner_error"  #: the planner raised, died or was killed

    @property
    def retryable(self) -> bool:
        return self in (PlanStatus.NO_SOLUTION, PlanStatus.TIME_LIMIT, PlanStatus.RECHECK_FAILED,
                        PlanStatus.PLANNER_ERROR)


@dataclass(frozen=True)
class PlannerSettings:
    """From ``planner`` by :func:`sdlrun.experiment.settings.planner_settings`."""

    algorithm: PlannerAlgorithm
    time_limit_s: float  # wall-clock cap
    range_rad: float
    goal_bias: float
    check_resolution_rad: float  # motion-check step (L2)
    simplify: bool
    max_iterations: int  # to find a solution
    refine_iterations: int  # RRT*: after the first solution
    joint_window_rad: float  # bounds: start/goal box widened by this
    recheck_resolution_rad: float  # final re-check (max-norm)
    straight_line_first: bool  # try the straight joint-space segment before searching


@dataclass
class PlanResult:
    status: PlanStatus
    reason: str
    planner: str  # a PlannerAlgorithm value, or STRAIGHT_LINE
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))  # (n, 6) rad
    iterations: int = 0
    iterations_to_first_solution: int = -1
    hit_time_limit: bool = False
    time_to_first_solution_s: float = float("nan")
    planning_time_s: float = float("nan")
    length_first_rad: float = float("nan")  # first solution
    length_raw_rad: float = float("nan")  # at the time limit, before simplification
    length_rad: float = float("nan")  # returned path
    clearance_m: float = float("nan")  # the returned path's least distance to an obstacle (true size)
    states: int = 0  # planner graph vertices
    collision_checks: int = 0
    checks_per_s: float = float("nan")
    attempts: int = 1  # searches run (plan_with_restarts)

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    def row(self) -> dict:
        d = asdict(self)
        d["solved"] = self.solved
        d.pop("waypoints")
        d["waypoints"] = len(self.waypoints)
        return d


def _state(space, q):
    s = space.allocState()
    for i, v in enumerate(q):
        s[i] = float(v)
    return s


def _path_array(path) -> np.ndarray:
    return np.array([[path.getState(i)[j] for j in range(6)] for i in range(path.getStateCount())])


def plan(scene: CollisionScene, q_start: np.ndarray, q_goal: np.ndarray, lower: np.ndarray, upper: np.ndarray,
         settings: PlannerSettings, seed: int) -> PlanResult:
    """Plan in this process. Deterministic only if OMPL's RNG has not been used here yet."""
    from ompl import util as ou

    name = PlannerAlgorithm(settings.algorithm)  # an unknown name raises ValueError
    w = settings.joint_window_rad
    lower = np.maximum(lower, np.minimum(q_start, q_goal) - w)
    upper = np.minimum(upper, np.maximum(q_start, q_goal) + w)
    bad = _endpoint_problem(scene, q_start, q_goal, lower, upper, name)
    if bad is not None:
        return bad
    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
    si, pdef = _problem(scene, q_start, q_goal, lower, upper, settings)
    planner = _planner(si, pdef, name, settings)
    res = PlanResult(PlanStatus.NOT_RUN, "", name)
    checks0 = scene.checks
    t0 = time.perf_counter()
    _solve(planner, pdef, res, settings, t0)
    _take_solution(si, pdef, res, settings, t0)
    res.planning_time_s = time.perf_counter() - t0
    _statistics(si, planner, res, scene.checks - checks0)
    if len(res.waypoints):
        _recheck(scene, res, settings)
    return res


def _problem(scene: CollisionScene, q_start, q_goal, lower, upper, settings: PlannerSettings):
    """OMPL's space information (joint bounds, the scene's validity checker at the settings'
    resolution) and the problem definition (start, goal, path-length objective)."""
    from ompl import base as ob

    space = ob.RealVectorStateSpace(6)
    bounds = ob.RealVectorBounds(6)
    for i in range(6):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    valid = scene.valid
    si.setStateValidityChecker(lambda s: valid((s[0], s[1], s[2], s[3], s[4], s[5])))
    si.setStateValidityCheckingResolution(settings.check_resolution_rad / space.getMaximumExtent())
    si.setup()
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(_state(space, q_start), _state(space, q_goal))
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    return si, pdef


def _planner(si, pdef, name: PlannerAlgorithm, settings: PlannerSettings):
    """The OMPL planner of ``name``, its range and goal bias set where it has them, set up."""
    from ompl import geometric as og

    planner = getattr(og, OMPL_PLANNERS[name])(si)
    if hasattr(planner, "setRange"):  # the tree planners; BIT* samples in batches, it has no step
        planner.setRange(settings.range_rad)
    if hasattr(planner, "setGoalBias"):
        planner.setGoalBias(settings.goal_bias)
    planner.setProblemDefinition(pdef)
    planner.setup()
    return planner


def _solve(planner, pdef, res: PlanResult, settings: PlannerSettings, t0: float) -> None:
    """Run the planner until its iteration budget (or ``refine_iterations`` past an anytime
    planner's first solution), or the time cap; counts iterations and the first solution in ``res``."""
    from ompl import base as ob

    star = res.planner in ANYTIME
    limit, budget, refine = settings.time_limit_s, settings.max_iterations, settings.refine_iterations
    has_cost = hasattr(planner, "bestCost")

    def first_cost() -> float:
        """The best solution's cost so far (inf: none yet): the anytime planners keep it; others post
        their solution to the problem definition."""
        if has_cost:
            return float(planner.bestCost().value())
        return float(pdef.getSolutionPath().length()) if pdef.hasExactSolution() else math.inf

    def terminate() -> bool:
        res.iterations += 1
        if star and res.iterations_to_first_solution < 0:
            cost = first_cost()
            if math.isfinite(cost):
                res.iterations_to_first_solution = res.iterations
                res.time_to_first_solution_s = time.perf_counter() - t0
                res.length_first_rad = cost
        if time.perf_counter() - t0 > limit:
            res.hit_time_limit = True
            return True
        first = res.iterations_to_first_solution
        return res.iterations >= budget or (first > 0 and res.iterations - first >= refine)

    planner.solve(ob.PlannerTerminationCondition(terminate))


def _take_solution(si, pdef, res: PlanResult, settings: PlannerSettings, t0: float) -> None:
    """The solution path into ``res`` (simplified within what is left of the time cap), or why none."""
    from ompl import base as ob
    from ompl import geometric as og

    if not pdef.hasExactSolution():
        res.status = PlanStatus.TIME_LIMIT if res.hit_time_limit else PlanStatus.NO_SOLUTION
        res.reason = (f"no solution within {settings.time_limit_s:g} s" if res.hit_time_limit else
                      f"no solution within {settings.max_iterations} iterations")
        return
    path = pdef.getSolutionPath()
    if res.planner not in ANYTIME:
        res.iterations_to_first_solution = res.iterations
        res.time_to_first_solution_s = time.perf_counter() - t0
        res.length_first_rad = float(path.length())
    res.length_raw_rad = float(path.length())
    if settings.simplify:  # bounded by what is left of the cap: the cap covers the whole plan
        limit = settings.time_limit_s
        og.PathSimplifier(si).simplify(
            path, ob.PlannerTerminationCondition(lambda: time.perf_counter() - t0 > limit), False)
    res.waypoints = _path_array(path)


def _statistics(si, planner, res: PlanResult, checks: int) -> None:
    """Graph size and collision-check figures of a finished search into ``res``."""
    from ompl import base as ob

    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    res.states = int(data.numVertices())
    res.collision_checks = checks
    res.checks_per_s = res.collision_checks / res.planning_time_s if res.planning_time_s > 0 else float("nan")


def _recheck(scene: CollisionScene, res: PlanResult, settings: PlannerSettings) -> None:
    """The returned path's length, its re-check at the obstacles' true size and fine resolution
    (SOLVED, with its clearance, or RECHECK_FAILED)."""
    res.length_rad = float(np.sum(np.linalg.norm(np.diff(res.waypoints, axis=0), axis=1)))
    with scene.exact():
        bad = scene.first_invalid(res.waypoints, settings.recheck_resolution_rad)
    if bad is None:
        res.status, res.reason = PlanStatus.SOLVED, "solved"
        res.clearance_m = scene.clearance_m(res.waypoints, CLEARANCE_RESOLUTION_RAD)
    else:
        res.status = PlanStatus.RECHECK_FAILED
        res.reason = f"path failed the {settings.recheck_resolution_rad:g} rad re-check"


def _endpoint_problem(scene: CollisionScene, q_start, q_goal, lower, upper, name: str) -> PlanResult | None:
    """A failed plan when the start or the goal is out of bounds or in collision, else None."""
    for label, q, bad in (("start", q_start, PlanStatus.START_INVALID), ("goal", q_goal, PlanStatus.GOAL_INVALID)):
        if np.any(q < lower - 1e-9) or np.any(q > upper + 1e-9):
            return PlanResult(bad, f"{label} configuration outside the joint bounds", name)
        hits = scene.collisions(q)
        if hits:
            a, b, d = hits[0]
            return PlanResult(bad, f"{label} configuration in collision: {a} vs {b} ({d * 1e3:.1f} mm)", name)
    return None
