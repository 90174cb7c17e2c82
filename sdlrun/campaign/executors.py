"""Executors: run trial ids and stream back :class:`TrialResult` values as trials finish.

All three run :func:`sdlrun.campaign.trial.run_trial`, an importable function (nothing is pickled from
``__main__``) that writes the trial's directory and, last and atomically, its ``result.json``; a trial
that raises is recorded there as outcome ``error``. What is shipped per task is the experiment as
JSON (a few kB) and a trial id; every worker keeps its imported modules and the generated URDF warm
across the trials it runs.

* ``serial``: in this process.
* ``local`` (``--workers N``): a ``spawn`` process pool. A worker that dies (segfault, OOM kill)
  breaks the pool; every unfinished trial then runs alone in a fresh one-worker pool, retried up to
  ``retries`` times, after which it is recorded as ``error`` ("worker process died").
* ``ray`` (``--executor ray [--address ADDR]``): Ray core tasks with ``max_retries`` for system
  failures; ``ray.init()`` without an address starts a local cluster (temp files under the system
  temp dir), with one it joins that cluster. Needs the ``sdlrun[ray]`` extra. Workers need no
  filesystem shared with the driver: each task gets the experiment JSON and a trial id, runs the trial
  in a scratch directory of its own and returns the trial's files as bytes with its result; the
  driver writes them (:func:`sdlrun.campaign.trial.run_trial_packed`, :func:`sdlrun.rundir.trials.store_packed`).
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import secrets
import socket
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from pathlib import Path

from sdlrun.campaign.environ import temporary_env
from sdlrun.campaign.trial import error_result, run_trial_json, run_trial_packed
from sdlrun.campaign.worker_init import one_thread_per_worker as _one_thread_per_worker
from sdlrun.choices import Executor
from sdlrun.errors import shown
from sdlrun.rundir.trials import TrialResult, store_packed
from sdlrun.tasks.common import trial_seed

__all__ = ["ENDPOINT_TIMEOUT_S", "ExecutorUnavailable", "check_ray", "isolated_trial", "run_trials", "worker_env"]


class ExecutorUnavailable(RuntimeError):
    """The requested executor cannot start (e.g. Ray not installed)."""


#: pool workers run one thread each: with as many workers as cores, the BLAS libraries' and OpenCV's
#: own thread pools only contend (two workers were ~20 % slower per trial than one, measured)
WORKER_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@contextmanager
def worker_env():
    """Set :data:`WORKER_THREAD_ENV` while workers are spawned (they read it before importing numpy)."""
    with temporary_env(WORKER_THREAD_ENV):
        yield


def _serial(exp_json: str, run_path: Path, trials: list[int]) -> Iterator[TrialResult]:
    for t in trials:
        yield run_trial_json(exp_json, str(run_path), t)


def isolated_trial(ctx, exp_json: str, run_path: Path, trial: int, retries: int, task=run_trial_json) -> TrialResult:
    """One trial alone in a fresh one-worker pool, retried when its worker dies."""
    for _ in range(retries + 1):
        pool = ProcessPoolExecutor(max_workers=1, mp_context=ctx, initializer=_one_thread_per_worker)
        try:
            with worker_env():
                future = pool.submit(task, exp_json, str(run_path), trial)
            return future.result()
        except BrokenProcessPool:
            continue
        finally:
            pool.shutdown(wait=False, cancel_futures=True)
    return error_result(trial, trial_seed_of(exp_json, trial), f"worker process died ({retries + 1} attempts)",
                        run_path)


def _local(exp_json: str, run_path: Path, trials: list[int], workers: int, retries: int,
           task=run_trial_json) -> Iterator[TrialResult]:
    """A pool of ``workers``; if a worker dies, every unfinished trial is rerun alone (so the trial that
    kills its worker is identified and the others are not charged for it). ``task`` is the importable
    trial function (tests substitute one)."""
    ctx = mp.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_one_thread_per_worker)
    with worker_env():
        futures = {pool.submit(task, exp_json, str(run_path), t): t for t in trials}
    unfinished: list[int] = []
    pending = set(futures)
    broken = False
    while pending:
        done, pending = wait(pending, return_when=FIRST_COMPLETED)
        for f in done:
            try:
                yield f.result()
            except BrokenProcessPool:
                broken = True
                unfinished.append(futures[f])
    pool.shutdown(wait=not broken, cancel_futures=True)
    for t in sorted(unfinished):
        yield isolated_trial(ctx, exp_json, run_path, t, retries, task)


def trial_seed_of(exp_json: str, trial: int) -> int:
    return trial_seed(int(json.loads(exp_json)["seed"]), trial)


#: how long an endpoint (a Ray cluster's address) may take to answer before the run is refused
ENDPOINT_TIMEOUT_S = 5.0


_RAY_STARTED_BY_CHECK = False  # check_ray connected: the run's Ray executor shuts the connection down


def _ray_init(ray, address: str | None) -> None:
    if address is None and not any(k in os.environ for k in ("RAY_AUTH_TOKEN", "RAY_AUTH_TOKEN_PATH")):
        # a throwaway local cluster: give it a fresh in-memory token so that Ray does not write one
        # to ~/.ray/auth_token (its session files stay under the system temp dir)
        os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    ray.init(address=address, include_dashboard=False, log_to_driver=False, configure_logging=False,
             runtime_env={"env_vars": WORKER_THREAD_ENV})


def check_ray(address: str | None, timeout_s: float = ENDPOINT_TIMEOUT_S) -> None:
    """Ray importable and, with ``address`` (``host:port``, ``ray://host:port`` or ``auto``), a TCP
    connection to it within ``timeout_s`` and then Ray's own connection (kept for the run); raises
    :class:`ExecutorUnavailable` naming the endpoint. Called before the run directory is written:
    ``ray.init`` on a wrong address used to fail (a traceback) after it."""
    global _RAY_STARTED_BY_CHECK
    try:
        import ray
    except ImportError:
        raise ExecutorUnavailable("--executor ray needs Ray: pip install 'sdlrun[ray]'") from None
    if address is None or ray.is_initialized():
        return
    if address != "auto":
        _reach(address, timeout_s)
    try:
        _ray_init(ray, address)
    except Exception as e:  # noqa: BLE001 - Ray raises its own errors (auth, version, connection)
        first = (str(e).strip().split(". ") or [type(e).__name__])[0][:240]
        raise ExecutorUnavailable(f"--address {address}: Ray could not connect: {type(e).__name__}: {first}"
                                  ) from None
    _RAY_STARTED_BY_CHECK = True


def _reach(address: str, timeout_s: float) -> None:
    """A TCP connection to ``address`` within ``timeout_s``, or :class:`ExecutorUnavailable`."""
    hostport = address.removeprefix("ray://")
    host, sep, port = hostport.rpartition(":")
    given = shown(address)
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ExecutorUnavailable(f"--address {given}: expected HOST:PORT (or ray://HOST:PORT, or auto)")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s):
            pass
    except UnicodeError:  # the IDNA codec refuses a label over 63 characters
        raise ExecutorUnavailable(f"--address {given}: not a host name (a label over 63 characters?)") from None
    except OSError as e:
        why = "no answer" if isinstance(e, TimeoutError) else (e.strerror or type(e).__name__).lower()
        raise ExecutorUnavailable(f"--address {given}: cannot reach the Ray cluster within {timeout_s:g} s "
                                  f"({why})") from None


def _ray(exp_json: str, run_path: Path, trials: list[int], address: str | None, retries: int) -> Iterator[TrialResult]:
    try:
        import ray
    except ImportError as e:
        raise ExecutorUnavailable("--executor ray needs Ray: pip install 'sdlrun[ray]'") from e
    global _RAY_STARTED_BY_CHECK
    started, _RAY_STARTED_BY_CHECK = _RAY_STARTED_BY_CHECK, False
    if not ray.is_initialized():
        _ray_init(ray, address)
        started = True
    try:
        remote = ray.remote(max_retries=retries)(run_trial_packed)
        refs = {remote.remote(exp_json, t): t for t in trials}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                try:
                    result, files = ray.get(ref)
                    store_packed(run_path, refs[ref], files)
                    yield result
                except ray.exceptions.RayError as e:  # retries exhausted (node or worker lost)
                    t = refs[ref]
                    yield error_result(t, trial_seed_of(exp_json, t), f"ray task failed: {type(e).__name__}", run_path)
    finally:
        if started:
            ray.shutdown()


def run_trials(exp_json: str, run_path: Path, trials: list[int], executor: Executor, workers: int = 1,
               address: str | None = None, retries: int = 2) -> Iterator[TrialResult]:
    """Yield each trial's result as it finishes (completion order; callers sort by trial id)."""
    try:
        executor = Executor(executor)
    except ValueError:
        raise ExecutorUnavailable(f"unknown executor {executor!r} ({', '.join(Executor)})") from None
    if executor is Executor.RAY:
        return _ray(exp_json, run_path, trials, address, retries)
    if workers <= 1 or len(trials) <= 1:  # Executor.LOCAL
        return _serial(exp_json, run_path, trials)
    return _local(exp_json, run_path, trials, min(workers, len(trials)), retries)
