"""Campaign progress: a rich bar on a terminal, plain periodic lines otherwise, nothing with --quiet."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

from sdlrun.choices import Outcome
from sdlrun.rundir.trials import TrialResult

__all__ = ["PlainProgress", "Progress", "RichProgress", "SweepProgress", "make_progress"]

#: campaigns with more trials than this print a plain progress line at most every LONG_CAMPAIGN_EVERY_S
LONG_CAMPAIGN_TRIALS = 20
LONG_CAMPAIGN_EVERY_S = 5.0


class Progress:
    """Interface (and the quiet implementation): start(total, already_done), advance(result), close()."""

    def start(self, total: int, done: int) -> None:
        self.total, self.done, self.failures, self.t0 = total, done, 0, time.monotonic()
        self._started_at = done

    def advance(self, r: TrialResult) -> None:
        self.done += 1
        self.failures += not Outcome(r.outcome).completed

    def close(self) -> None:
        pass

    def show(self, done: int, failures: int, text: str) -> None:
        """Display a campaign's state that another counts (a sweep's): nothing here."""

    def eta_s(self) -> float:
        ran = self.done - self._started_at
        left = self.total - self.done
        return (time.monotonic() - self.t0) / ran * left if ran else float("nan")


class PlainProgress(Progress):
    """One line per finished trial, or at most every ``every_s`` seconds for long campaigns."""

    def __init__(self, echo: Callable[[str], None], every_s: float | None = None):
        self.echo, self.every_s, self._last = echo, every_s, -1e9

    def start(self, total: int, done: int) -> None:
        super().start(total, done)
        if self.every_s is None:
            self.every_s = 0.0 if total <= LONG_CAMPAIGN_TRIALS else LONG_CAMPAIGN_EVERY_S

    def advance(self, r: TrialResult) -> None:
        super().advance(r)
        now = time.monotonic()
        if now - self._last >= self.every_s or self.done == self.total:
            self._last = now
            eta = self.eta_s()
            self.echo(f"trial {r.trial} done ({self.done}/{self.total}): {r.outcome} ({r.reason}); "
                      f"failures {self.failures}" + (f"; ETA {eta:.0f} s" if eta == eta else ""))

    def show(self, done: int, failures: int, text: str) -> None:
        now = time.monotonic()
        if now - self._last >= self.every_s or done == self.total:
            self._last = now
            self.echo(text)


class RichProgress(Progress):
    def __init__(self, to_stderr: bool = False):
        self.to_stderr = to_stderr

    def start(self, total: int, done: int) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn
        from rich.progress import Progress as Bar

        super().start(total, done)
        from rich.console import Console

        self.bar = Bar(TextColumn("trials"), BarColumn(), MofNCompleteColumn(), TextColumn("failures {task.fields[f]}"),
                       TimeRemainingColumn(), transient=False, console=Console(stderr=self.to_stderr))
        self.bar.start()
        self.task = self.bar.add_task("trials", total=total, completed=done, f=0)

    def advance(self, r: TrialResult) -> None:
        super().advance(r)
        self.bar.update(self.task, completed=self.done, f=self.failures)

    def show(self, done: int, failures: int, text: str) -> None:
        self.bar.update(self.task, completed=done, f=failures)

    def close(self) -> None:
        self.bar.stop()


class SweepProgress(Progress):
    """One progress for a whole sweep: each point's run feeds it (:meth:`point`), so the console keeps
    one line — points and trials done, the outcomes that are failures counted by outcome (those a
    sweep expects, e.g. ``unstable`` in a stability map, apart), the ETA from the measured trial rate
    — printed through ``inner`` (a bar, plain lines or nothing)."""

    def __init__(self, inner: Progress, *, points: int, expected: frozenset = frozenset()):
        self.inner, self.points, self.expected = inner, points, expected
        self.point_index, self.by_outcome = 0, {}

    def start(self, total: int, done: int) -> None:
        super().start(total, done)
        self.inner.start(total, done)

    def point(self, index: int) -> Progress:
        """The progress a point's run reports to (its start and close are the sweep's own)."""
        self.point_index = index
        return _PointProgress(self)

    def advance(self, r: TrialResult) -> None:
        self.done += 1
        outcome = str(r.outcome)
        if not Outcome(outcome).completed:
            key = f"{outcome} (expected)" if outcome in self.expected else outcome
            self.by_outcome[key] = self.by_outcome.get(key, 0) + 1
            self.failures += outcome not in self.expected
        self.inner.show(self.done, self.failures, self.line())

    def close(self) -> None:
        self.inner.close()

    def line(self) -> str:
        counts = ", ".join(f"{k} {v}" for k, v in sorted(self.by_outcome.items())) or "none"
        eta = self.eta_s()
        return (f"sweep: point {self.point_index + 1}/{self.points}, trials {self.done}/{self.total}; not completed: "
                f"{counts}" + (f"; ETA {eta:.0f} s" if eta == eta else ""))


class _PointProgress(Progress):
    """A sweep point's view of the sweep's progress: only its trials' results pass."""

    def __init__(self, sweep: SweepProgress):
        self.sweep = sweep

    def start(self, total: int, done: int) -> None:
        pass

    def advance(self, r: TrialResult) -> None:
        self.sweep.advance(r)

    def close(self) -> None:
        pass


def make_progress(quiet: bool, echo: Callable[[str], None], to_stderr: bool = False) -> Progress:
    """Nothing when ``quiet``; a bar on a terminal (stderr's with ``to_stderr``); else plain lines via
    ``echo``, at most one every 5 s once a campaign has more than 20 trials (set in ``start``)."""
    if quiet:
        return Progress()
    if (sys.stderr if to_stderr else sys.stdout).isatty():
        return RichProgress(to_stderr)
    return PlainProgress(echo)
