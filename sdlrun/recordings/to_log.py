"""From a recording's streams to a control log in the robot base frame (numpy only).

The conventions (docs/ros2.md):

* the wrench is the force the environment (the person) applies to the tool, F_ext of eq10, in its
  header frame W; in base axes F_B = R_B_W(t) F_W (a force at a point: the rotation alone; the
  lever arm changes the torque only). ``reaction`` sensors report −F_ext: the sign is flipped;
* the tool position x is the origin of the tool frame in the base, T_base_tool(t) from the
  transform tree (or a pose topic, moved into the base through the tree);
* the nominal x_d is the reference topic where there is one; otherwise the tool's mean position
  over the rest before the push (the samples more than ``rest_margin_s`` before the onset, which
  the metrics' pulse threshold finds in the force); the whole log when there is no push;
* every stream is interpolated linearly onto one uniform grid at the wrench's median period,
  over the span all required streams cover, since the metrics' filters assume uniform samples;
* the force is tared: its mean over the first ``tare_s`` of the grid is subtracted, as a controller
  tares its sensor before it starts (a real F/T sensor reads a few tenths of a newton with nothing
  touching it, more than the metrics' pulse threshold); ``tare_s`` 0 keeps the force as recorded;
* a recording has one force, the measured one: ``f_meas`` is it as recorded and tared (what a controller
  saw), and ``f_ext`` — in a simulation the ground-truth push, which the metrics use to find the
  push's onset and release and to drive the closed-form model — is its zero-phase low-pass at
  ``push_filter_hz`` (second-order Butterworth, forward and backward), so that sensor noise is
  not taken for a push (measured: 0.3 N of white noise per axis crosses a 0.5 N threshold at the
  end of every recording, and the release, hence recovery and settling, would be found there).

What the recording does not carry is nan in the log (x_cmd without a command, Δx_adm, τ, q).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdlrun.control.log import ControlLog, Phase
from sdlrun.core.analysis.estimators import pulse_window
from sdlrun.recordings.streams import RecordingError, Series, Streams, check_stamps
from sdlrun.recordings.tf_tree import TransformError

__all__ = ["Frames", "push_estimate", "recording_log"]


@dataclass(frozen=True)
class Frames:
    """The frames and conventions of an import: positions and forces go into ``base``; the tool is
    the origin of ``tool`` (unless a pose topic gives it); ``reaction``: the sensor reports −F_ext."""

    base: str = "base"
    tool: str = "tool0"
    reaction: bool = False
    force_threshold_N: float = 1.0
    rest_margin_s: float = 0.1
    push_filter_hz: float = 10.0
    tare_s: float = 0.25


def _interp(s: Series, t: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(t, s.t_s, s.values[:, j]) for j in range(s.values.shape[1])])


def _in_base(st: Streams, s: Series, frames: Frames, t: np.ndarray, point: bool) -> np.ndarray:
    """A stream's vectors at t in base axes: rotated (and, for a ``point``, translated) by T_base_frame(t)."""
    v = _interp(s, t)
    if s.frame in ("", frames.base):
        return v
    try:
        T = st.tf.lookup(frames.base, s.frame, t)
    except TransformError as e:
        raise RecordingError([f"{st.source}: {s.topic}: frame {s.frame!r}: {e}"]) from None
    out = np.einsum("nij,nj->ni", T[:, :3, :3], v)
    return out + T[:, :3, 3] if point else out


def _grid(st: Streams, frames: Frames, streams: list[Series]) -> np.ndarray:
    """The uniform grid over the common span (the tf edges on the tool's path included)."""
    T = float(np.median(np.diff(st.wrench.t_s)))
    lo = max(s.t_s[0] for s in streams)
    hi = min(s.t_s[-1] for s in streams)
    if st.pose is None:
        for f in (frames.base, frames.tool):
            if f not in st.tf.frames:
                known = ", ".join(sorted(st.tf.frames)[:10]) or "none"
                raise RecordingError([f"{st.source}: /tf: no frame {f!r} (frames in the recording: {known}); "
                                      "name them with --tf PARENT:CHILD or give --pose-topic"])
        lo2, hi2 = st.tf.span(frames.base, frames.tool)
        lo, hi = max(lo, lo2), min(hi, hi2)
    if hi - lo < 10 * T:
        raise RecordingError([f"{st.source}: the wrench and the tool pose overlap for {max(hi - lo, 0):.3f} s only"])
    n = int(np.floor((hi - lo) / T + 1e-9)) + 1
    return lo + T * np.arange(n)


def push_estimate(F_N: np.ndarray, dt_s: float, cutoff_hz: float) -> np.ndarray:
    """The push estimated from a measured force (n, 3): its zero-phase 2nd-order Butterworth low-pass
    at ``cutoff_hz`` (unfiltered when the cutoff is at or above Nyquist or the log is too short), padded
    by even reflection at the ends: scipy's default odd reflection doubles the end sample's noise
    into a transient (measured: 0.59 N at the first sample of 0.2 N noise, above a 0.5 N threshold)."""
    from scipy.signal import butter, filtfilt

    nyq = 0.5 / dt_s
    if cutoff_hz >= nyq or F_N.shape[0] < 16:
        return F_N.copy()
    b, a = butter(2, cutoff_hz / nyq)
    return filtfilt(b, a, F_N, axis=0, padtype="even")  # odd padding turns the first sample's noise into a spike


def recording_log(st: Streams, frames: Frames) -> ControlLog:
    """The control log of a recording (module docstring); raises :class:`RecordingError`."""
    required = [s for s in (st.wrench, st.pose, st.reference) if s is not None]
    optional = [s for s in (st.command,) if s is not None]
    problems = [p for s in [*required, *optional] for p in check_stamps(s, st.source)]
    if st.joints is not None:
        problems += check_stamps(st.joints, st.source, values=False)
    if problems:
        raise RecordingError(problems)
    t = _grid(st, frames, required)
    F = _in_base(st, st.wrench, frames, t, point=False) * (-1.0 if frames.reaction else 1.0)
    push = push_estimate(F, float(t[1] - t[0]), frames.push_filter_hz)
    if frames.tare_s > 0:
        tare = t - t[0] < frames.tare_s
        spread = float(np.linalg.norm(push[tare].max(axis=0) - push[tare].min(axis=0)))  # peak to peak
        if spread > frames.force_threshold_N:
            raise RecordingError([f"{st.source}: {st.wrench.topic}: the force varies by {spread:.2f} N (peak to peak) "
                                  f"within the tare window (the first {frames.tare_s:g} s, whose mean is taken as "
                                  "zero): a push there? give --tare-s 0 or a shorter one"])
        bias = F[tare].mean(axis=0)
        F, push = F - bias, push - bias  # the filter is linear with unit DC gain: tare before or after alike
    if st.pose is not None:
        x = _in_base(st, st.pose, frames, t, point=True)
    else:
        try:
            x = st.tf.lookup(frames.base, frames.tool, t)[:, :3, 3]
        except TransformError as e:
            raise RecordingError([f"{st.source}: /tf: {e}"]) from None
    log = ControlLog.zeros(t.size, Phase.HOLD)
    log.t_s[:] = t - t[0]
    log.x[:] = x
    log.f_meas[:] = F  # a recording has one force: what the sensor measured (the controller's input)
    log.f_ext[:] = push
    if st.reference is not None:
        log.x_d[:] = _in_base(st, st.reference, frames, t, point=True)
    else:
        win = pulse_window(log.t_s, log.f_ext, frames.force_threshold_N)
        rest = np.ones(t.size, bool) if win is None else log.t_s < win[0] - frames.rest_margin_s
        if not rest.any():
            rest[0] = True
        log.x_d[:] = x[rest].mean(axis=0)
    log.x_cmd[:] = np.nan if st.command is None else _in_base(st, st.command, frames, t, point=True)
    log.dx_adm[:] = np.nan
    log.q[:] = log.qd[:] = log.tau[:] = np.nan
    if st.joints is not None:
        J = st.joints
        inside = (t >= J.t_s[0]) & (t <= J.t_s[-1])
        vals = _interp(J, t[inside])
        log.q[inside], log.qd[inside], log.tau[inside] = vals[:, :6], vals[:, 6:12], vals[:, 12:18]
    return log
