"""``task: grasp``: vision → IK → RRT* → admittance execution → grasp, one seeded trial.

1. Scene: the holder and book at a seeded pose within the config ranges, the distractors, the
   trial's light; the arm at the observation pose (IK of ``camera.observe_*``, or of the first retry
   viewpoint whose pose clears the map when it does not); settle and tare.
2. Vision (:mod:`.look`): render the eye-in-hand RGB-D frame, detect the cover, check the
   detection is plausible; otherwise look again from the next retry viewpoint.
3. Targets from the *detection* (:mod:`.targets`): both finger orientations, ranked by
   reachability, clearance and IK margin; the top edge refined from the depth image.
4. A plan (:mod:`.plan`: the straight joint-space segment when free, else RRT*, forked and
   seeded) to the pre-grasp in a planning scene of the known world and the detected book, timed by
   ``planner.timing``; x_d(t) = FK(q(t)).
5. Execution under admittance with the force pulses (``transit``). On release: ``resume`` keeps the
   plan; ``replan`` (for K_d = 0) plans again from where the person left the arm. Then ``recover``.
6. Grasp: descend under admittance (a push pauses the descent; contact against the motion near the
   grasp ends the descent there, further up it is a collision), then with the admittance frozen
   close, lift, hold, with the contact protective-stop limit. ``grasp_success`` = book raised ≥
   ``success_lift_m`` and touching both fingers at the end.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path

import numpy as np

from sdlrun.choices import CameraMount, ForcePhase, OnRelease, Outcome
from sdlrun.control.log import Phase
from sdlrun.control.loop import AdmittanceExecutor, ExecutionResult, SegmentOutcome
from sdlrun.core.motion.trajectory import HoldPose, MinJerkLine
from sdlrun.experiment.schema import Experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.dynamics import force_profile, metric_settings
from sdlrun.experiment.settings.planning import ik_settings
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.experiment.settings.vision import detector_settings
from sdlrun.planning.ik import solve_ik
from sdlrun.planning.scene import CollisionScene
from sdlrun.robot.model import ArmModel
from sdlrun.rundir.trials import PLANS_KEY, TrialResult
from sdlrun.sim.cover import cover_template
from sdlrun.sim.distractors import add_static_box, place_distractors
from sdlrun.sim.engines import open_collision_scene, open_world
from sdlrun.sim.grasp_scene import add_book_in_holder, book_pose_base
from sdlrun.sim.protocol import WorldLike
from sdlrun.tasks.common import TrialFailed, pulse_draws
from sdlrun.tasks.grasp import setup as gs
from sdlrun.tasks.grasp.look import Observation, observe
from sdlrun.tasks.grasp.monitor import DescentMonitor, RecoveryMonitor, ReleaseMonitor
from sdlrun.tasks.grasp.outputs import write_grasp_outputs
from sdlrun.tasks.grasp.plan import PlanStage
from sdlrun.tasks.grasp.record import GraspFiles, GraspJudgement, GraspRecord, GraspScene
from sdlrun.tasks.grasp.targets import GraspTargets, NoGrasp, choose_grasp, measure_top_edge, refinement
from sdlrun.vision.features import Template
from sdlrun.vision.pipeline import Detector, DetectorSettings

MAX_APPROACH_INTERRUPTIONS = 3
#: the descent lasts at least this long, however short the distance (s)
MIN_DESCENT_S = 0.5
#: the descent segment runs this long past its min-jerk profile, so the tool arrives (s)
DESCENT_SETTLE_S = 0.2
#: s the tool holds the grasp point with the admittance frozen before the fingers close
CLOSE_SETTLE_S = 0.2
#: m the grasp closes above the point where the descent felt contact
CONTACT_BACKOFF_M = 0.002
#: the trial outcome of a segment that ended the trial
_SEGMENT_FAILURES = {SegmentOutcome.PROTECTIVE_STOP: Outcome.PROTECTIVE_STOP, SegmentOutcome.UNSTABLE: Outcome.UNSTABLE,
                     SegmentOutcome.ERROR: Outcome.ERROR}
_UP = np.array([0.0, 0.0, 1.0])  # the base frame's vertical (the base only yaws)


@lru_cache(maxsize=4)
def cover_detector(texture: str, width_m: float, height_m: float, settings: DetectorSettings) -> Detector:
    """The cover's detector, made once per process (its template features and matcher index are the
    costly part; a detection depends on its frame only: see :meth:`Detector.homography`)."""
    return Detector(Template(cover_template(texture, width_m, height_m)), settings)


class GraspTrial(PlanStage):
    """One grasp trial's stages, each returning what the next needs; what a stage measured goes into
    the typed ``record`` (deterministic: the metrics row), ``files`` (logs, plans, the vision record,
    the true boxes) and ``timing`` (wall clock). Its public motion stages (:meth:`joints`,
    :meth:`solve_ik`, :meth:`plan`, :meth:`execute`) are what a look uses
    (:class:`~sdlrun.tasks.grasp.look.LookContext`)."""

    def __init__(self, exp: Experiment, seed: int, world: WorldLike):
        self.exp, self.seed, self.world = exp, seed, world
        self.rng = np.random.default_rng(seed)
        self.arm = ArmModel(world.urdf)
        self.settings = control_settings(exp)
        self.forces = force_profile(exp, seed)
        o = exp.object
        self.template = cover_template(o.texture, o.size_m[1], o.size_m[2])
        self.detector = cover_detector(o.texture, o.size_m[1], o.size_m[2], detector_settings(exp))
        self.executor = AdmittanceExecutor(world, self.arm, self.settings, seed=seed)
        self.executor.start_deadline(exp.sim.trial_timeout_s)
        self.record = GraspRecord(pulse_draws=pulse_draws(exp, self.forces))
        self.files = GraspFiles()
        self.phase_ends: dict[ForcePhase, float] = {}  # execution clock at the end of each phase
        self.timing: dict = {}  # wall clock (timing.csv), never in metrics.csv
        self.lo, self.hi = self.arm.lower, self.arm.upper
        self.walls: list = []  # the virtual walls of the plans (controller.virtual_wall)

    # --- helpers ---------------------------------------------------------------------------
    def execute(self, reference, duration_s: float, phase: Phase, admittance: bool = True, monitor=None,
              stop_N: float | None = None) -> ExecutionResult:
        """One segment, within what is left of the trial's simulated time (``sim.max_duration_s``)."""
        budget = self.exp.sim.max_duration_s - self.executor.t_s
        clipped = budget < duration_s - 1e-9
        if clipped:
            duration_s = max(0.0, budget)
        t0 = time.perf_counter()
        res = self.executor.run_segment(reference, self.forces, duration_s, admittance, monitor, phase, stop_N)
        self.timing["execute_s"] = self.timing.get("execute_s", 0.0) + time.perf_counter() - t0
        self.files.logs.append(res.log)
        if res.outcome in _SEGMENT_FAILURES:
            raise TrialFailed(_SEGMENT_FAILURES[res.outcome], res.reason)
        if clipped and res.outcome is SegmentOutcome.OK:
            raise TrialFailed(Outcome.GRASP_FAILED, f"out of simulated time: sim.max_duration_s = "
                                                    f"{self.exp.sim.max_duration_s:g} s used up in the "
                                                    f"{phase.name.lower()} phase")
        return res

    @property
    def t_s(self) -> float:
        """The execution clock (s), the control log's ``t_s``."""
        return self.executor.t_s

    def joints(self) -> np.ndarray:
        """The measured joint angles (rad)."""
        return self.world.read_arm().q

    def solve_ik(self, T: np.ndarray, q_near: np.ndarray, frame: str, what: str, collision_free=None) -> np.ndarray:
        """Joint angles nearest ``q_near`` putting ``frame`` at T (among collision-free ones, when
        ``collision_free`` is given)."""
        t0 = time.perf_counter()
        r = solve_ik(self.arm, T[:3, 3], T[:3, :3], q_near, settings=ik_settings(self.exp), rng=self.rng, frame=frame,
                     collision_free=collision_free)
        self.timing["ik_s"] = self.timing.get("ik_s", 0.0) + time.perf_counter() - t0
        if not r.success:
            raise TrialFailed(Outcome.IK_FAILED, f"{what}: {r.reason}")
        return r.q

    @contextmanager
    def _phase(self, phase: ForcePhase):
        """A phase of the trial: its start starts the pulses tied to it; its end is recorded (also
        when a stage fails inside it), to report pulses that outlast it."""
        self.forces.start_phase(phase, self.executor.t_s)
        try:
            yield
        finally:
            self.phase_ends[phase] = self.executor.t_s

    # --- stages ----------------------------------------------------------------------------
    def setup(self) -> GraspScene:
        """Holder and book at a seeded pose, the distractors, the light; the arm at the observation
        pose, settled and tared."""
        exp, w = self.exp, self.world
        o = exp.object
        T_dock = gs.sample_docking(exp, self.rng)
        T_B_holder_map = gs.sample_holder(exp, w, self.rng)  # where the lab's map puts it
        T_B_holder = T_dock @ T_B_holder_map
        book = add_book_in_holder(w, w.T_W_B @ T_B_holder, o.size_m, self.template, o.mass_kg, o.friction)
        fixtures = tuple(gs.shelf_fixtures(exp, T_B_holder, self.rng))
        for f in fixtures:
            add_static_box(w, f.half_extents_m, f.T_B_box, rgba=(0.72, 0.62, 0.45, 1.0), name=f.name)
        holder_half = float(np.hypot(o.size_m[0] / 2 + 0.013, o.size_m[1] / 2 + 0.01))
        distractors = tuple(place_distractors(w, o.distractors, T_B_holder_map, holder_half, self.rng, T_dock))
        self.record.distractors = len(distractors)
        light = gs.sample_light(exp, self.rng)
        w.couple_fingers()
        q_start = np.asarray(exp.robot.start_joints_rad, float)
        first, skipped = 0, []
        if exp.camera.mount is CameraMount.EYE_IN_HAND:  # among the poses that clear what the map shows
            first, q_start, skipped = self._first_viewpoint(distractors, fixtures, q_start)
        w.reset_arm(q_start)
        w.hold_fingers(exp.gripper.stroke_m, exp.gripper.force_N)
        p0, R0 = self.arm.fk(q_start)
        pre = self.executor.settle(HoldPose(p0, R0))
        if pre.outcome is not SegmentOutcome.OK:
            raise TrialFailed(_SEGMENT_FAILURES[pre.outcome], pre.reason)
        return GraspScene(book, book_pose_base(w, book), distractors, light, fixtures, first, tuple(skipped))

    def _first_viewpoint(self, distractors, fixtures, q_near: np.ndarray) -> tuple[int, np.ndarray, list[str]]:
        """The first viewpoint (the observation pose, then ``vision.retry_viewpoints``) with an IK
        solution clear of what the map shows: (its index, q, why each earlier one was not taken);
        ``ik_failed`` with every viewpoint's reason when none has one."""
        exp, w = self.exp, self.world
        boxes = gs.known_boxes(w, distractors, fixtures) + [gs.placement_region(exp, w, 0.03)]
        skipped: list[str] = []
        outcome = Outcome.IK_FAILED
        with open_collision_scene(w.spec.engine, urdf=w.urdf, boxes=boxes, margin_m=exp.planner.collision_margin_m,
                              finger_opening_m=exp.gripper.stroke_m) as ps:
            for k, (eye, target) in enumerate(gs.viewpoints(exp)):
                what = "observation pose" if k == 0 else f"viewpoint {k + 1}"
                try:
                    return k, self.solve_ik(gs.observation_tool0(exp, eye, target), q_near, "tool0", what,
                                            collision_free=ps.valid), skipped
                except TrialFailed as e:
                    outcome = e.outcome
                    skipped.append(f"look {k + 1}: viewpoint out of reach ({e.reason})")
        raise TrialFailed(outcome, "; ".join(skipped))

    def observe(self, scene: GraspScene) -> Observation:
        """The detected book (:func:`sdlrun.tasks.grasp.look.observe`: looks again when needed)."""
        obs, look, why = observe(self, scene)
        self.record.take_look(look)
        self.files.vision = look.vision
        self.files.camera = look.frames
        self.timing["render_s"] = self.timing.get("render_s", 0.0) + look.render_s
        if look.detection_latency_ms is not None:
            self.timing["detection_latency_ms"] = look.detection_latency_ms
        if obs is None:
            raise TrialFailed(Outcome.NO_DETECTION, why)
        return obs

    def targets(self, obs: Observation, planning_scene: CollisionScene) -> GraspTargets:
        """The ranked grasp (:func:`sdlrun.tasks.grasp.targets.choose_grasp`), its top edge refined
        from the look's depth image."""
        exp = self.exp
        measured = measure_top_edge(obs.frame, obs.T_B_cam, obs.T_B_cover, exp.object.size_m) \
            if exp.grasp.refine_from_depth else None
        dz = refinement(measured)
        self.record.top_edge_offset_mm = float("nan") if measured is None else 1000 * measured
        self.record.grasp_refinement_mm = 1000 * dz

        def ik(T, q_near, what):
            try:
                return self.solve_ik(T, q_near, "tcp", what)
            except TrialFailed as e:
                raise NoGrasp(e.outcome, e.reason) from None

        try:
            t = choose_grasp(obs.T_B_book, exp.object.size_m, g=exp.grasp, q_now=self.joints(), up_B=_UP,
                             top_offset_m=dz, ik=ik,
                             scene=planning_scene, lo=self.lo, hi=self.hi)
        except NoGrasp as e:
            raise TrialFailed(e.outcome, e.reason) from None
        self.record.grasp_candidates, self.record.grasp_ik_margin_rad = t.candidates, t.margin_rad
        return t

    def transit(self, scene: CollisionScene, targets: GraspTargets) -> None:
        """Plan to the pre-grasp and execute under admittance (replanning after a release if so
        configured), then recover at the pre-grasp."""
        exp = self.exp
        replan = exp.controller.on_release is OnRelease.REPLAN
        ref = self.plan(scene, self.joints(), targets.q_pre)
        replans = 0
        with self._phase(ForcePhase.TRANSIT):
            while True:
                mon = ReleaseMonitor(exp.grasp, self.settings.rate_hz) \
                    if replan and replans < exp.planner.max_replans else None
                res = self.execute(ref, ref.duration_s, Phase.TRANSIT, monitor=mon)
                if res.outcome is not SegmentOutcome.STOPPED:
                    break
                replans += 1
                self.executor.adm.reset()
                ref = self.plan(scene, self.joints(), targets.q_pre)
        self.record.replans = replans
        self.record.transit_duration_s = self.phase_ends[ForcePhase.TRANSIT] - self.forces.phase_starts["transit"]
        with self._phase(ForcePhase.RECOVER):
            self._recover(HoldPose(targets.T_pre[:3, 3], targets.T_pre[:3, :3]))

    def _recover(self, hold: HoldPose) -> None:
        """Hold until no push is felt and the tool is back on the plan (``recover`` phase)."""
        g = self.exp.grasp
        res = self.execute(hold, g.recovery_timeout_s, Phase.RECOVER, monitor=RecoveryMonitor(g, self.settings.rate_hz))
        last = self.files.logs[-1]
        dev = last.deviation[-1] if len(last) else np.full(3, np.nan)
        self.record.recovered_deviation_cm = 100 * float(np.linalg.norm(dev))
        if res.outcome is not SegmentOutcome.STOPPED:
            raise TrialFailed(Outcome.GRASP_FAILED, f"tool not back within {g.recovery_tolerance_m * 1e3:g} mm "
                                                    f"of the plan after {g.recovery_timeout_s:g} s")

    def _descend(self, p_grasp: np.ndarray, R: np.ndarray, p_from: np.ndarray) -> np.ndarray:
        """The descent: a push pauses it (hold, recover, go on from there); contact against the motion
        within ``contact_window_m`` of the grasp ends it where it is; further up it is a collision.
        Returns the TCP position the grasp closes at."""
        g = self.exp.grasp
        self.record.approach_interruptions, self.record.contact_above_grasp_mm = 0, float("nan")
        for _ in range(MAX_APPROACH_INTERRUPTIONS + 1):
            down = p_grasp - p_from
            t_down = max(MIN_DESCENT_S, float(np.linalg.norm(down)) / g.approach_speed_m_s)
            mon = DescentMonitor(g, self.settings.rate_hz, -_UP)
            res = self.execute(MinJerkLine(p_from, R, down, 0.0, t_down), t_down + DESCENT_SETTLE_S, Phase.DESCENT,
                             monitor=mon, stop_N=g.contact_stop_N)
            if res.outcome is not SegmentOutcome.STOPPED:
                return p_grasp
            here = self.files.logs[-1].x_d[-1].copy()
            if mon.contact:
                # close where the tool is (x_d ran on into the contact; the joint loop would press
                # it there once the admittance is frozen), backed off a little
                here = self.files.logs[-1].x[-1] + CONTACT_BACKOFF_M * _UP
                above = float((here - p_grasp) @ _UP)
                self.record.contact_above_grasp_mm = 1000 * above
                if above > g.contact_window_m:
                    raise TrialFailed(Outcome.PROTECTIVE_STOP, f"unexpected contact {100 * above:.1f} cm above the "
                                                               f"grasp during the descent ({res.reason})")
                return here
            p_from = here
            self.record.approach_interruptions += 1
            self._recover(HoldPose(p_from, R))
        raise TrialFailed(Outcome.GRASP_FAILED, f"descent interrupted more than {MAX_APPROACH_INTERRUPTIONS} times")

    def grasp(self, scene: GraspScene, targets: GraspTargets) -> GraspJudgement:
        """Descend, close, lift and hold; judge the grasp from the physics (a failed judgement ends
        the trial as ``grasp_failed``)."""
        g, w = self.exp.grasp, self.world
        R = targets.T_pre[:3, :3]
        # the finger closing axis (TCP x) against the true book's thickness axis, as lines
        cos = abs(float(R[:, 0] @ scene.T_B_book0[:3, 0]))
        self.record.finger_axis_error_deg = float(np.degrees(np.arccos(min(1.0, cos))))
        # the planned grasp height against the true top edge less grasp.depth_m
        T0, h = scene.T_B_book0, self.exp.object.size_m[2]
        top_true = float(T0[2, 3] + T0[2, 2] * h / 2)
        self.record.grasp_height_error_mm = 1000 * (float(targets.T_grasp[2, 3]) - (top_true - g.depth_m))
        with self._phase(ForcePhase.DESCENT):
            p_grasp = self._descend(targets.T_grasp[:3, 3], R, targets.T_pre[:3, 3])
        # The admittance is frozen from here on (the payload would read as a push). Its state is reset
        # first, so that the joint loop holds the grasp point itself: a displacement left by a sensor
        # offset (a few N of tare residual or drift are millimetres at K_d) would close the fingers
        # off the book's centre and wedge it against the holder.
        # The joint loop gets there before the fingers close: fingers that grip while the tool is still
        # moving drag the book against its holder (tens of N, up to the torque limits).
        self.executor.adm.reset()
        up = g.lift_m * _UP
        with self._phase(ForcePhase.CLOSE):
            self.execute(HoldPose(p_grasp, R), CLOSE_SETTLE_S, Phase.CLOSE, admittance=False, stop_N=g.contact_stop_N)
            w.hold_fingers(0.0, self.exp.gripper.force_N)  # position-controlled, force-limited at gripper.force_N
            self.execute(HoldPose(p_grasp, R), g.close_s, Phase.CLOSE, admittance=False, stop_N=g.contact_stop_N)
        with self._phase(ForcePhase.LIFT):
            self.execute(MinJerkLine(p_grasp, R, up, 0.0, g.lift_s), g.lift_s, Phase.LIFT, admittance=False,
                       stop_N=g.contact_stop_N)
        with self._phase(ForcePhase.GRASP_HOLD):
            self.execute(HoldPose(p_grasp + up, R), g.hold_s, Phase.GRASP_HOLD, admittance=False,
                       stop_N=g.contact_stop_N)
        j = self.judge(scene)
        r = self.record
        r.book_lift_cm, r.finger_contacts_left, r.finger_contacts_right = 100 * j.lift_m, j.contacts_left, \
            j.contacts_right
        if not j.success:
            raise TrialFailed(Outcome.GRASP_FAILED, j.reason)
        return j

    def judge(self, scene: GraspScene) -> GraspJudgement:
        """The grasp judged from the physics: the book's rise since the start and the fingers' contacts."""
        lift = float(book_pose_base(self.world, scene.book)[2, 3] - scene.T_B_book0[2, 3])
        left, right = self.world.finger_contacts(scene.book.book)
        return GraspJudgement(lift, left, right, self.exp.grasp.success_lift_m)


def run_grasp_trial(exp: Experiment, trial: int, seed: int, trial_dir: Path, plots: bool = True) -> TrialResult:
    t0 = time.perf_counter()
    outcome, reason = Outcome.SUCCESS, "book lifted and held"
    targets: GraspTargets | None = None
    with open_world(world_spec(exp)) as world:
        tr = GraspTrial(exp, seed, world)
        try:
            scene = tr.setup()
            tr.files.scene = gs.scene_record(world, scene.T_B_book0, exp.object.size_m, scene.distractors,
                                             scene.fixtures)
            tr.timing["setup_s"] = time.perf_counter() - t0
            obs = tr.observe(scene)
            boxes = gs.planning_boxes(world, obs.T_B_book, exp.object.size_m, scene.distractors,
                                      fixtures=scene.fixtures)
            with open_collision_scene(world.spec.engine, urdf=world.urdf, boxes=boxes,
                                      margin_m=exp.planner.collision_margin_m,
                                      finger_opening_m=exp.gripper.stroke_m) as planning_scene:
                targets = tr.targets(obs, planning_scene)
                tr.transit(planning_scene, targets)
            tr.grasp(scene, targets)
        except TrialFailed as f:
            outcome, reason = f.outcome, f.reason
    tr.record.force_warnings = tr.forces.outlasting({str(k): v for k, v in tr.phase_ends.items()})
    if tr.walls:  # also when the trial ended on the way
        tr.record.virtual_wall_s = sum(w.limited_steps for w in tr.walls) / tr.settings.rate_hz
    tr.record.grasp_success = outcome is Outcome.SUCCESS
    t_write = time.perf_counter()
    metrics = write_grasp_outputs(trial_dir, tr.record, tr.files, gains=tr.settings.gains,
                                  timeseries_format=exp.output.timeseries_format,
                                  plots=plots, metric_settings=metric_settings(exp), targets=targets,
                                  camera_frames=exp.output.camera_frames)
    if tr.files.plans:  # every plan's record (wall clock and counts): planner.log, timing.csv
        tr.timing[PLANS_KEY] = [{"plan": i, **p.row()} for i, p in enumerate(tr.files.plans)]
    tr.timing["write_s"] = time.perf_counter() - t_write
    tr.timing["trial_wall_s"] = time.perf_counter() - t0
    return TrialResult(trial, seed, outcome, reason, metrics, tr.timing)
