"""The pool workers' initializer, in a module of its own that imports nothing heavy: a spawned worker
unpickles its initializer first, and this one makes the worker die with its parent before the slow
imports (numpy, OpenCV, pydantic, the experiment schema: ~1.5 s), which once left workers and the
resource tracker orphaned (~630 MB each) when the parent was killed in its first seconds. The
only earlier step of a spawned worker is importing the parent's main module (the ``sdlrun`` script:
typer, ~0.3 s).

Imports the standard library only; a test holds it to that.
"""

from __future__ import annotations

import os

__all__ = ["die_with_parent", "one_thread_per_worker"]


def die_with_parent() -> None:
    """The worker ends when the process that started it dies (Linux: PR_SET_PDEATHSIG; elsewhere
    a watchdog thread that polls the parent's pid), so killing a run stops its queued trials too."""
    import signal
    import sys
    import threading
    import time

    parent = os.getppid()
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG = 1
            if os.getppid() != parent:  # the parent died before the call
                os._exit(1)
            return
        except (OSError, AttributeError):
            pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def one_thread_per_worker() -> None:
    """Pool worker initializer: first dies with its parent, then one OpenCV thread (the executors'
    WORKER_THREAD_ENV caps the BLAS threads)."""
    die_with_parent()
    import cv2

    cv2.setNumThreads(1)
