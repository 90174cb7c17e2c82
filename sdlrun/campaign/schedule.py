"""One schedule for a sweep on a local process pool: every (point, trial) pair goes into the same
queue, so a sweep of one-trial points keeps every worker busy (each point run on its own would run
its single trial alone).

Points are opened in sweep order, at most :data:`OPEN_PER_WORKER` per worker at a time (each holds
its run directory's lock while its trials run); a point is finished — its run-level tables, its
effort study, its manifest (:func:`sdlrun.campaign.runner.finish_run`) — as soon as its last trial
is in. Each trial depends only on its experiment and its id, and a point's tables are rebuilt from
its trials' ``result.json`` files in trial order, so the files are byte-identical to a serial run's.
``--resume`` works per pair: a point's recorded trials are kept. A worker that dies breaks the pool:
every trial in flight then runs alone in a fresh one-worker pool (as :mod:`.executors` does) and a
new pool takes the rest.
"""

from __future__ import annotations

import multiprocessing as mp
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from sdlrun.campaign.executors import isolated_trial, worker_env
from sdlrun.campaign.trial import run_trial_json
from sdlrun.campaign.worker_init import one_thread_per_worker
from sdlrun.rundir.directory import RunDir
from sdlrun.rundir.summary import RunSummary
from sdlrun.rundir.trials import load_result

__all__ = ["OPEN_PER_WORKER", "run_points_pooled"]

#: points open at once per worker (each holds its directory's lock): enough to keep the queue full
OPEN_PER_WORKER = 2


class _Open:
    """A point whose trials are in flight: its run directory, its experiment JSON, the trials left."""

    def __init__(self, point, run: RunDir, todo: list[int]):
        self.point, self.run, self.left = point, run, set(todo)
        self.exp_json = point.exp.model_dump_json()


def _pool(workers: int) -> ProcessPoolExecutor:
    with worker_env():
        return ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                   initializer=one_thread_per_worker)


def run_points_pooled(points: list, parent: Path, *, workers: int, resume: bool, force: bool, retries: int = 2,
                      progress=None, echo: Callable[[str], None] | None = None) -> dict[int, RunSummary]:
    """Run every point's trials through one pool of ``workers``; {point index: its summary}."""
    from sdlrun.campaign.runner import finish_run

    queue, opened, futures, summaries = deque(points), {}, {}, {}
    pool = _pool(workers)

    def finish(i: int) -> None:
        o = opened.pop(i)
        summaries[i] = finish_run(o.run, o.point.exp, echo)

    def open_next() -> None:
        p = queue.popleft()
        sub = parent / "points" / p.dirname
        again = resume and (sub / "manifest.json").is_file()
        run = RunDir(sub, p.exp, resume=again, force=force)
        todo = [t for t in range(p.exp.trials.count) if not (again and load_result(run.path, t) is not None)]
        opened[p.index] = o = _Open(p, run, todo)
        with worker_env():
            for t in todo:
                futures[pool.submit(run_trial_json, o.exp_json, str(run.path), t)] = (p.index, t)
        if not todo:
            finish(p.index)

    try:
        while queue and len(opened) < OPEN_PER_WORKER * workers:
            open_next()
        while futures:
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            broken = False
            for f in done:
                i, t = futures.pop(f)
                o = opened[i]
                try:
                    r = f.result()
                except BrokenProcessPool:  # this trial alone, in a fresh pool (it may be the one that killed it)
                    broken = True
                    r = isolated_trial(mp.get_context("spawn"), o.exp_json, o.run.path, t, retries)
                if progress is not None:
                    progress.advance(r)
                o.left.discard(t)
                if not o.left:
                    finish(i)
            if broken:  # the rest of the pool's work goes to a new pool
                pool.shutdown(wait=False, cancel_futures=True)
                pool = _pool(workers)
                stale, futures = futures, {}
                for i, t in stale.values():
                    with worker_env():
                        futures[pool.submit(run_trial_json, opened[i].exp_json, str(opened[i].run.path), t)] = (i, t)
            while queue and len(opened) < OPEN_PER_WORKER * workers:
                open_next()
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for o in opened.values():
            o.run.release()
        raise
    pool.shutdown(wait=True)
    return summaries
