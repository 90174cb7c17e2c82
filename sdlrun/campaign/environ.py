"""Environment variables set for a block and restored after it (the pool's thread caps while its
workers spawn, MLflow's request limits while its store is checked). Standard library only."""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager

__all__ = ["temporary_env"]


@contextmanager
def temporary_env(values: Mapping[str, str]) -> Iterator[None]:
    """``os.environ`` updated with ``values`` inside the block; each variable restored (or removed,
    when it was unset) afterwards, also when the block raises."""
    old = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
