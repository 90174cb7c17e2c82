"""Run directories: atomic file writes, resolved config, provenance manifest.

Layout of a run directory::

    <out>/config.resolved.yaml     experiment after overrides and defaults
    <out>/manifest.json            command, times, git commit, versions, seed, host (written last)
    <out>/trials/<id>/...          per-trial files (timeseries.csv, plots)
    <out>/metrics.csv              one row per trial (written after all trials)

Every file goes through a temporary file in the same directory and ``os.replace``, so a reader
never sees a half-written file; ``manifest.json`` carries ``complete: true`` only once the
run-level summaries exist, so a killed run never looks complete.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import io
import json
import os
import platform
import socket
import stat
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from sdlrun.atomic import replace_atomic
from sdlrun.errors import InputProblems
from sdlrun.experiment.schema import Experiment

KEY_PACKAGES = ("sdlrun", "numpy", "scipy", "pydantic", "typer", "pybullet", "mujoco", "pin", "ompl",
                "opencv-python-headless", "pandas", "matplotlib", "airo-models")


def _file_mode() -> int:
    """0o666 less the process umask (what ``open`` would give; ``mkstemp`` always gives 0o600)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def write_atomic(path: Path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` via a temp file and rename (atomic on POSIX). The file's mode
    follows the umask, as a plainly opened file's would (0o644 under 022)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    return replace_atomic(path, payload, _file_mode())


def write_csv_atomic(path: Path, frame) -> Path:
    """Write a pandas DataFrame as CSV atomically (fixed float format for byte-stable output)."""
    buf = io.StringIO()
    frame.to_csv(buf, index=False, float_format="%.9g", lineterminator="\n")
    return write_atomic(path, buf.getvalue())


def write_array_csv_atomic(path: Path, columns: tuple[str, ...] | list[str], array) -> Path:
    """A float array as CSV, byte-identical to :func:`write_csv_atomic` of the same frame (``%.9g``,
    NaN as an empty field) but ~4× faster: one ``%`` format per row instead of pandas' per-value path
    (a trial log is ~40 columns × thousands of rows)."""
    import numpy as np

    a = np.asarray(array, dtype=float).reshape(-1, len(columns))
    fmt = ",".join(["%.9g"] * len(columns))
    rows = [fmt % tuple(r) for r in a.tolist()]
    if np.isnan(a).any():
        rows = [",".join("" if v == "nan" else v for v in r.split(",")) if "nan" in r else r for r in rows]
    body = "\n".join(rows)
    return write_atomic(path, ",".join(columns) + "\n" + (body + "\n" if rows else ""))


def experiment_yaml(exp: Experiment) -> str:
    return yaml.safe_dump(exp.model_dump(mode="json"), sort_keys=False)


def default_run_dir(exp: Experiment, root: Path = Path("results")) -> Path:
    """``results/<name>/<UTC timestamp>`` (suffix -2, -3 ... if taken)."""
    if exp.output.dir:
        return Path(exp.output.dir)
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")
    base = root / exp.name / stamp
    out, n = base, 1
    while out.exists():
        n += 1
        out = base.with_name(f"{stamp}-{n}")
    return out


def _git_commit() -> str | None:
    try:
        here = Path(__file__).resolve().parents[2]
        r = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True)  # local
        return r.stdout.strip() or None if r.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in KEY_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def read_manifest(path: Path) -> dict[str, Any]:
    """``path/manifest.json`` as a mapping; OutputDirError (one line) when missing or damaged."""
    from sdlrun.rundir.safe_files import UnsafeFileError, loads_bounded, read_regular, why_json

    f = Path(path) / "manifest.json"
    try:  # never through a link, never a FIFO (which would hang the read)
        m = loads_bounded(read_regular(f, max_bytes=50_000_000).decode("utf-8"))
    except FileNotFoundError:
        raise OutputDirError([f"{f}: missing (not an sdlrun run directory)"]) from None
    except UnsafeFileError as e:
        raise OutputDirError(e.problems) from None
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise OutputDirError([f"{f}: unreadable ({why_json(e)})"]) from None
    if not isinstance(m, dict):
        raise OutputDirError([f"{f}: expected a JSON object, got {type(m).__name__}"])
    return m


class OutputDirError(InputProblems):
    """A run directory that cannot be written (exists as a file, under a file, read-only, in use)."""


#: the run directory's lock file (held with flock while a run writes; released when its process ends)
LOCK_FILE = ".sdlrun.lock"


FILES_KEY = "files"
#: the manifest fields a resume reads, with the JSON types each may have (absent is fine)
_RESUME_TYPES: dict[str, tuple[type, ...]] = {"command": (list,), "resumes": (list,), "started_utc": (str,),
                                              "complete": (bool,), "sweep": (dict,)}


_TYPE_NAMES = {int: "a whole number ≥ 0", list: "a list", dict: "an object", str: "text", bool: "true or false",
               type(None): "null"}


def field_type_problem(m: dict[str, Any], types: dict[str, tuple[type, ...]]) -> str | None:
    """The first field of a manifest named in ``types`` whose JSON value is none of its types, as
    ``key is VALUE, expected TYPES`` (a boolean is not a number; whole numbers are ≥ 0), or None.
    Absent fields are fine. Resume and report check the fields they read with it."""
    for key, allowed in types.items():
        if key not in m:
            continue
        v = m[key]
        wrong_bool = isinstance(v, bool) and bool not in allowed
        negative = isinstance(v, int) and not isinstance(v, bool) and v < 0
        if not isinstance(v, allowed) or wrong_bool or negative:
            return f"{key} is {json.dumps(v)[:40]}, expected {' or '.join(_TYPE_NAMES[t] for t in allowed)}"
    return None


def _check_own_subdirs(path: Path, resume: bool) -> None:
    """A run writes only into its own ``trials/`` and ``points/`` (never through a link, never over
    a file), and a fresh run never into a directory that holds a run already."""
    for sub in ("trials", "points"):
        d = path / sub
        if d.is_symlink() or (os.path.lexists(d) and not d.is_dir()):
            what = "a symbolic link" if d.is_symlink() else "not a directory"
            raise OutputDirError([f"{d}: {what}; a run writes only into its own directories (remove it)"])
    if not resume and os.path.lexists(path / "manifest.json"):
        raise OutputDirError([f"{path}: holds a run already (manifest.json); `sdlrun simulate --resume {path}` "
                              "completes it, or choose another --out"])


def written_sizes(directory: Path, exclude: tuple[str, ...] = ()) -> dict[str, int]:
    """{relative POSIX path: size in bytes} of every regular file under ``directory`` (links not
    followed; ``trials/`` and ``points/`` are recorded by their own trials and points)."""
    out: dict[str, int] = {}
    for root, dirs, files in os.walk(directory):
        rel_root = Path(root).relative_to(directory)
        if rel_root == Path("."):
            dirs[:] = [d for d in dirs if d not in ("trials", "points")]
        for name in files:
            p = Path(root) / name
            rel = (rel_root / name).as_posix()
            if rel in exclude:
                continue
            st = os.lstat(p)
            if stat.S_ISREG(st.st_mode):
                out[rel] = st.st_size
    return dict(sorted(out.items()))


def prepare_output_dir(path: Path) -> Path:
    """Check (before anything is written) that ``path`` can be a run directory and create it.
    Raises :class:`OutputDirError` with one line."""
    path = Path(path)
    for parent in [path, *path.parents]:
        if parent.exists() and not parent.is_dir():
            what = "exists and is not a directory" if parent == path else f"is under {parent}, which is a file"
            raise OutputDirError([f"{path}: {what}"])
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputDirError([f"{path}: cannot create the run directory ({e.strerror})"]) from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputDirError([f"{path}: not writable"])
    return path


def lock_output_dir(path: Path) -> int:
    """Take the run directory's lock (an flock on LOCK_FILE); another live writer → OutputDirError.
    Returns the descriptor, to keep open for as long as the run writes."""
    import fcntl

    lock = Path(path) / LOCK_FILE
    try:  # never through a link: a planted .sdlrun.lock symlink would have the run truncate its target
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK, _file_mode())
    except OSError as e:
        why = "a symbolic link" if lock.is_symlink() else (e.strerror or "unusable")
        raise OutputDirError([f"{lock}: {why}; refusing to use it as the run's lock (remove it)"]) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise OutputDirError([f"{lock}: not a regular file; refusing to use it as the run's lock (remove it)"])
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise OutputDirError([f"{path}: another sdlrun run is writing to this directory; wait for it, or choose "
                              "another --out"]) from None
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()} {socket.gethostname()}\n".encode())
    return fd


class RunDir:
    """A run directory being written. Create it only after the config validated: the directory is
    checked, created and locked first (:func:`prepare_output_dir`, :func:`lock_output_dir`)."""

    def __init__(self, path: Path, exp: Experiment, command: list[str] | None = None, resume: bool = False,
                 force: bool = False):
        self.path = prepare_output_dir(Path(path))
        self.lock_fd = lock_output_dir(self.path)
        self.exp = exp
        self.started = _dt.datetime.now(_dt.UTC)
        self.command = list(command if command is not None else sys.argv)
        #: kept in every manifest write (e.g. a sweep's specification, for its resume)
        self.info: dict[str, Any] = {}
        self.was_complete = False  # resume: the manifest said the run had finished
        self.resumes: list[dict[str, Any]] = []
        try:  # a refused directory is unlocked again, whatever refused it
            _check_own_subdirs(self.path, resume)
            if resume:
                self._resume(force)
            else:
                text = experiment_yaml(exp)
                write_atomic(self.path / "config.resolved.yaml", text)
                self.config_sha256 = hashlib.sha256(text.encode()).hexdigest()
        except OutputDirError:
            self.release()
            raise
        self.write_manifest(complete=False)

    def _resume(self, force: bool) -> None:
        """Keep the original command and start, record this resume, and refuse a config edited
        since the start (its sha256 differs from the one the manifest recorded) unless ``force``."""
        from sdlrun.rundir.safe_files import UnsafeFileError, read_regular

        old = read_manifest(self.path)
        try:
            stored = read_regular(self.path / "config.resolved.yaml")
        except UnsafeFileError as e:
            raise OutputDirError(e.problems) from None
        except OSError as e:
            raise OutputDirError([f"{self.path / 'config.resolved.yaml'}: unreadable ({e.strerror})"]) from None
        bad = field_type_problem(old, _RESUME_TYPES)
        if isinstance(old.get("sweep"), dict) and not isinstance(old["sweep"].get("cli_sweep", []), list):
            bad = bad or "sweep.cli_sweep is not a list"
        if bad:
            raise OutputDirError([f"{self.path / 'manifest.json'}: {bad}; the run directory is damaged"])
        self.config_sha256 = hashlib.sha256(stored).hexdigest()
        recorded = old.get("config_sha256")
        self.was_complete = old.get("complete") is True
        if not isinstance(recorded, str) and not force:
            raise OutputDirError([f"{self.path / 'manifest.json'}: config_sha256 is missing, so an edit of "
                                  "config.resolved.yaml since the start cannot be ruled out (--force resumes anyway)"])
        if isinstance(recorded, str) and recorded != self.config_sha256 and not force:
            raise OutputDirError([f"{self.path / 'config.resolved.yaml'}: edited since the run started (sha256 "
                                  f"{self.config_sha256[:12]} != {recorded[:12]} recorded in manifest.json); resuming "
                                  "would mix two configurations in one run (--force resumes anyway)"])
        if isinstance(old.get("command"), list):
            self.resumes = list(old.get("resumes") or []) + [{"command": self.command,
                                                             "started_utc": self.started.isoformat()}]
            self.command = [str(c) for c in old["command"]]
        try:
            self.started = _dt.datetime.fromisoformat(str(old.get("started_utc")))
        except ValueError:
            pass
        self.info = {k: old[k] for k in ("sweep",) if k in old}

    def release(self) -> None:
        """Give up the lock (also released when the process ends)."""
        if self.lock_fd is not None:
            os.close(self.lock_fd)
            self.lock_fd = None

    def manifest(self, complete: bool, extra: dict[str, Any] | None = None) -> dict[str, Any]:
        m = {
            "command": self.command,
            "config_sha256": self.config_sha256,
            "experiment": self.exp.name,
            "task": self.exp.task,
            "seed": self.exp.seed,
            "engine": str(self.exp.sim.engine),  # its version is under versions
            "started_utc": self.started.isoformat(),
            "finished_utc": _dt.datetime.now(_dt.UTC).isoformat() if complete else None,
            "complete": complete,
            "git_commit": _git_commit(),
            "versions": _versions(),
            "host": {"name": socket.gethostname(), "platform": platform.platform(), "cpus": os.cpu_count()},
        }
        if complete:  # what the run wrote, so a reader can tell a file cut at a row boundary
            m[FILES_KEY] = written_sizes(self.path, exclude=("manifest.json", LOCK_FILE))
        if self.resumes:
            m["resumes"] = self.resumes
        m.update(self.info)
        if extra:
            m.update(extra)
        return m

    def write_manifest(self, complete: bool, extra: dict[str, Any] | None = None) -> None:
        write_atomic(self.path / "manifest.json", json.dumps(self.manifest(complete, extra), indent=2) + "\n")
