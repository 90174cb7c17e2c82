"""Every fixed choice of sdlrun, defined once as a string enum (standard library only).

The config schema types its fields with these (so YAML, the JSON Schema and the CLI show the same
values), and the code that acts on a choice dispatches over the enum exhaustively: an unknown
value raises instead of falling through to a default. Members are ``str``, so they compare equal
to, and are written to CSV/JSON as, their values.
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["CameraMount", "ContactSurface", "ControlMode", "DepthProfile", "Discretisation", "DistractorKind",
           "Executor", "FeatureDetector", "ForcePhase", "HomographyEstimator", "MatcherKind", "OnRelease", "Outcome",
           "PlannerAlgorithm", "PlotsMode", "PoseMethod", "PulseShape", "RatioTest", "SensorProfile", "SweepMode",
           "Task"]


class Task(StrEnum):
    """What one trial does (registry: :mod:`sdlrun.tasks.registry`)."""

    GRASP = "grasp"  #: vision → IK → RRT* → admittance execution → grasp
    HOLD = "hold"  #: hold the start pose under the pushes; the admittance check against theory
    CONTACT = "contact"  #: move into a compliant surface under admittance, press, retract (contact stability)


class ContactSurface(StrEnum):
    """``contact.surface``: where the compliant surface of ``task: contact`` stands."""

    TABLE = "table"  #: a horizontal pad under the tool (normal +z, base frame)
    WALL = "wall"  #: a vertical wall ahead of the tool (normal -x: it faces the robot)


class Outcome(StrEnum):
    """How a trial ended (``metrics.csv`` → ``outcome``); every value but ``error`` is a result."""

    SUCCESS = "success"  #: grasp: the book was lifted and held
    OK = "ok"  #: hold: the execution completed
    NO_DETECTION = "no_detection"
    IK_FAILED = "ik_failed"
    PLAN_FAILED = "plan_failed"
    PROTECTIVE_STOP = "protective_stop"
    UNSTABLE = "unstable"  #: the stability guard ended the execution (a growing or sustained oscillation)
    GRASP_FAILED = "grasp_failed"
    ERROR = "error"  #: the trial's software raised (exit code 1)

    @property
    def completed(self) -> bool:
        """The task did what it was asked (success for a grasp, ok for a hold)."""
        return self in (Outcome.SUCCESS, Outcome.OK)


class EffortBaseline(StrEnum):
    """What the effort study compares the admittance with, in the order the study pulls (and the
    headline's choices, ``effort.baseline``)."""

    FREE_DRIVE = "free_drive"  #: hand guiding (zero impedance but the inertia): the configured M_d, B_d with K_d = 0
    PAPER_GAINS = "paper_gains"  #: the paper's stated gains (effort.paper_gains: M_d 5, B_d 50, K_d 100)
    HIGH_DAMPING = "high_damping"  #: the configured M_d, K_d with B_d = effort.high_damping_B_Ns_m (a number)
    STOP_AND_GUIDE = "stop_and_guide"  #: the arm stops when touched, then switches to hand guiding
    STIFF = "stiff"  #: the position-controlled arm: a hand cannot move it (reported beside, never a baseline)


class ControlMode(StrEnum):
    PID = "pid"  #: joint-velocity PID on torques (the paper's loop)
    IDEAL = "ideal"  #: velocity reference sent to PyBullet's velocity motors (comparison only)


class Discretisation(StrEnum):
    ZOH = "zoh"  #: exact zero-order hold
    SEMI_IMPLICIT = "semi_implicit"  #: symplectic Euler


class PulseShape(StrEnum):
    STEP = "step"
    RAMP = "ramp"
    HALF_SINE = "half_sine"


class OnRelease(StrEnum):
    """What a grasp trial does when a push is released during the transit."""

    RESUME = "resume"  #: keep the plan; the spring brings the tool back
    REPLAN = "replan"  #: plan again from where the person left the arm (for K_d = 0)


class PlannerAlgorithm(StrEnum):
    RRT_STAR = "rrt_star"
    RRT_CONNECT = "rrt_connect"
    BIT_STAR = "bit_star"
    INFORMED_RRT_STAR = "informed_rrt_star"


class TimingMethod(StrEnum):
    """How a planned joint path is timed (sdlrun/planning/timing.py)."""

    TOPPRA = "toppra"  #: time-optimal along a spline through the waypoints (TOPP-RA), limits on the whole path
    TRAPEZOID = "trapezoid"  #: a trapezoid per straight segment, at rest at every waypoint


class FeatureDetector(StrEnum):
    SIFT = "sift"
    ORB = "orb"
    ASIFT = "asift"


class RatioTest(StrEnum):
    """``vision.pairs.ratio_test``: which second neighbour the ratio test compares with."""

    LOWE = "lowe"  #: the second-nearest descriptor
    FGINN = "fginn"  #: the first neighbour whose keypoint lies beyond fginn_radius_px of the first's (MODS)


class HomographyEstimator(StrEnum):
    """``vision.pairs.estimator``: OpenCV's robust homography estimators."""

    RANSAC = "ransac"
    PROSAC = "prosac"  #: USAC_PROSAC: samples the best-ranked matches first
    MAGSAC = "magsac"  #: USAC_MAGSAC (MAGSAC++)
    ACCURATE = "accurate"  #: USAC_ACCURATE (graph-cut local optimisation)


class MatcherKind(StrEnum):
    FLANN = "flann"  #: kd-tree (float descriptors)
    BF = "bf"  #: brute force (Hamming for binary descriptors)


class PoseMethod(StrEnum):
    THREE_POINT = "three_point"  #: the paper's three depth-lifted points (eq3-eq5)
    PLANE_FIT = "plane_fit"  #: a plane fitted to depth-lifted points inside the quad


class CameraMount(StrEnum):
    EYE_IN_HAND = "eye_in_hand"
    FIXED = "fixed"


class Executor(StrEnum):
    LOCAL = "local"  #: this process (one worker) or a local process pool
    RAY = "ray"  #: Ray core tasks on a local or remote cluster


class SensorProfile(StrEnum):
    """Wrist force/torque sensor profiles (figures and sources: docs/sensors.md)."""

    IDEAL = "ideal"  #: the simulator's exact reading
    UR5E_BUILTIN = "ur5e_builtin"  #: the UR5e's built-in wrist F/T sensor
    ATI_AXIA80_M20 = "ati_axia80_m20"  #: a research-grade six-axis sensor


class DepthProfile(StrEnum):
    """Depth camera profiles (docs/sensors.md)."""

    IDEAL = "ideal"  #: the renderer's exact z-depth
    REALSENSE_D435 = "realsense_d435"  #: Intel RealSense D435-class stereo depth


class ForcePhase(StrEnum):
    """Phases a push can be tied to (``forces[i].phase``; grasp trials, and press/retract of contact
    trials): its ``start_s`` counts from the phase's first start."""

    TRANSIT = "transit"  #: the planned path to the pre-grasp (replans included)
    RECOVER = "recover"  #: the wait at the pre-grasp until the push is released and the tool is back
    DESCENT = "descent"  #: the descent to the grasp, with the pauses a push causes
    CLOSE = "close"
    LIFT = "lift"
    GRASP_HOLD = "grasp_hold"
    PRESS = "press"  #: task: contact, the hold against the surface
    RETRACT = "retract"  #: task: contact, the move back to the start

    @property
    def task(self) -> str:
        """The task whose trials pass this phase."""
        return "contact" if self in (ForcePhase.PRESS, ForcePhase.RETRACT) else "grasp"


class PlotsMode(StrEnum):
    """Which trials draw their own figures (force, displacement, 3-D path); ``sdlrun report`` draws
    the run's figures from the logs either way."""

    ALL = "all"
    FIRST = "first"  #: trial 0 only (figures are off the campaign's hot path)
    NONE = "none"

    def draws(self, trial: int) -> bool:
        return self is PlotsMode.ALL or (self is PlotsMode.FIRST and trial == 0)


class DistractorKind(StrEnum):
    BOOK = "book"  #: another book with another cover, standing on the table
    BOX = "box"  #: a plain box


class SweepMode(StrEnum):
    GRID = "grid"  #: every combination of the values
    ZIP = "zip"  #: the i-th values together


class TimeseriesFormat(StrEnum):
    CSV = "csv"  #: text, 9 significant digits, readable anywhere
    PARQUET = "parquet"  #: pyarrow, float32 except the clock and phase (sdlrun/rundir/timeseries.py)


#: scikit-image photographs a cover texture may name (all ship with scikit-image, no download)
COVER_PHOTOS = ("astronaut", "brick", "camera", "cat", "checkerboard", "chelsea", "clock", "coffee", "coins",
                "colorwheel", "grass", "gravel", "horse", "hubble_deep_field", "immunohistochemistry", "logo",
                "microaneurysms", "moon", "page", "retina", "rocket", "text")
