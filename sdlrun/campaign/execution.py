"""How a run's trials are executed (one record every campaign entry point takes)."""

from __future__ import annotations

from dataclasses import dataclass

from sdlrun.choices import Executor

__all__ = ["Execution"]


@dataclass(frozen=True, kw_only=True)
class Execution:
    """How a run's trials are executed: the executor (serial or process pool ``local``, ``ray``), its
    workers, a Ray cluster's address (None: a local one); ``resume`` completes an existing run
    directory (``force``: even one whose config was edited since the start)."""

    executor: Executor = Executor.LOCAL
    workers: int = 1
    address: str | None = None
    resume: bool = False
    force: bool = False
