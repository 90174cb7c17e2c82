"""Fuzz the config front door: hostile YAML documents through ``load_experiment`` (as ``sdlrun
validate`` runs it). Counts tracebacks (any exception but ConfigError) and documents taking > 2 s.

    .venv/bin/python benchmarks/fuzz_config.py [--docs 2000] [--seed 0] [--show 5]

Documents (seeded): mutations of the shipped configs (a value replaced by NaN, ±inf, huge or tiny
numbers, strings, lists, mappings, deep nesting; keys dropped or added), hostile YAML (recursive and
chained anchors, alias bombs, deep nesting, tags such as ``!!int x``, ``!!python/object``, binary,
BOMs), and small documents whose defaulted sections conflict with one given value.
"""

from __future__ import annotations

import argparse
import copy
import random
import signal
import tempfile
import time
import traceback
from pathlib import Path

import yaml

from sdlrun.experiment.loader import ConfigError, load_experiment

ROOT = Path(__file__).resolve().parent.parent
WEIRD = [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 5e-324, 0, -1, 10**20, -(10**20), 2**63,
         "nan", "inf", "", "x" * 5000, "/nonexistent.png", "__doc__", "download_all", "..", "/dev/null", None, True,
         [], {}, [1, 2, 3], {"a": 1}, [[[[1]]]], 1e-10, 0.001, 1e5, "../../etc", "-q", "random_horizontal"]


class Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise Timeout()


def leaves(d, path=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from leaves(v, path + (k,))
    elif isinstance(d, list) and d and not all(isinstance(x, (int, float)) for x in d):
        for i, v in enumerate(d):
            yield from leaves(v, path + (i,))
    yield path


def set_at(d, path, value):
    for p in path[:-1]:
        d = d[p]
    if path:
        d[path[-1]] = value


def mutate(base: dict, rng: random.Random) -> str:
    d = copy.deepcopy(base)
    paths = list(leaves(d))
    for _ in range(rng.randint(1, 3)):
        p = rng.choice(paths)
        if not p:
            continue
        choice = rng.random()
        try:
            if choice < 0.7:
                set_at(d, p, rng.choice(WEIRD))
            elif choice < 0.85:
                parent = d
                for q in p[:-1]:
                    parent = parent[q]
                if isinstance(parent, dict):
                    parent.pop(p[-1], None)
            else:
                nested = rng.choice(WEIRD)
                for _ in range(rng.randint(1, 40)):
                    nested = {"k": nested}
                set_at(d, p, nested)
        except (KeyError, IndexError, TypeError):
            pass
    return yaml.safe_dump(d, sort_keys=False, allow_unicode=True)


def hostile(rng: random.Random) -> str | bytes:
    kind = rng.randrange(14)
    n = rng.randint(2, 2000)
    if kind == 0:
        return "name: a\nfoo: &a [*a]\n"
    if kind == 1:
        return "name: a\nx: " + "[" * n + "]" * n + "\n"
    if kind == 2:
        lines = ["a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]"]
        for i in range(1, rng.randint(5, 12)):
            lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
        return "name: a\n" + "\n".join(lines) + "\n"
    if kind == 3:
        return f"name: a\nseed: !!int {rng.choice(['x', '1.5', '0xZZ'])}\n"
    if kind == 4:
        return "name: a\nseed: !!float abc\n"
    if kind == 5:
        return "name: !!python/object:os.system [echo]\n"
    if kind == 6:
        return bytes(rng.randrange(256) for _ in range(rng.randint(1, 300)))
    if kind == 7:
        return "\ufeffname: a\ntask: hold\n"
    if kind == 8:
        return "name: a\n" + "x:\n" + "".join("  " * i + "- \n" for i in range(1, n // 10 + 2))
    if kind == 9:
        return "name: a\n" + "".join(f"k{i}: {i}\n" for i in range(n))
    if kind == 10:
        return "name: a\nsim: {dt_s: 5.0e-324}\ncontroller: {rate_hz: 1.0e-10}\n"
    if kind == 11:
        return f"name: a\ncontroller: {{rate_hz: {rng.choice([300, 1e-10, 7, 1e9])}}}\n"
    if kind == 12:
        return "name: a\n" + "{" * n + "}" * n + "\n"
    return "name: a\nx: &x {a: *x}\n"


def conflict(rng: random.Random) -> str:
    """A small document whose defaulted sections disagree with one given value."""
    key, value = rng.choice([("controller", {"rate_hz": 300}), ("controller", {"admittance": {"M_d": 0.05}}),
                             ("sim", {"dt_s": 0.0015}), ("sim", {"max_duration_s": 0.5}),
                             ("hold", {"move_duration_s": 100}), ("forces", [{"direction": "-y", "magnitude_N": 5,
                                                                             "start_s": 50, "duration_s": 1}]),
                             ("controller", {"tare_s": 2.0}), ("camera", {"near_m": 5.0}),
                             ("vision", {"image_scale": 0.001}), ("trials", {"light_ambient_range": [0.9, 0.1]})])
    return yaml.safe_dump({"name": "a", "task": rng.choice(["hold", "grasp"]), key: value})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--docs", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--show", type=int, default=5)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    bases = [yaml.safe_load(p.read_text()) for p in sorted((ROOT / "configs").rglob("*.yaml"))]
    signal.signal(signal.SIGALRM, _alarm)
    counts = {"refused": 0, "accepted": 0, "traceback": 0, "over_2s": 0, "hang": 0}
    shown: list[str] = []
    slowest = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(a.docs):
            r = rng.random()
            doc = mutate(rng.choice(bases), rng) if r < 0.6 else hostile(rng) if r < 0.85 else conflict(rng)
            f = Path(tmp) / f"d{i}.yaml"
            f.write_bytes(doc if isinstance(doc, bytes) else doc.encode("utf-8"))
            t0 = time.perf_counter()
            signal.alarm(10)
            try:
                load_experiment(f, [])
                counts["accepted"] += 1
            except ConfigError as e:
                counts["refused"] += 1
                if len(e.problems) != 1 and not e.problems:
                    counts["traceback"] += 1
            except Timeout:
                counts["hang"] += 1
                shown.append(f"doc {i}: > 10 s\n{str(doc)[:300]}")
            except BaseException as e:  # noqa: BLE001 - counting exactly these
                counts["traceback"] += 1
                if len(shown) < a.show:
                    shown.append(f"doc {i}: {type(e).__name__}: {e}\n{str(doc)[:300]}\n"
                                 + "".join(traceback.format_exception(e)[-3:]))
            finally:
                signal.alarm(0)
            dt = time.perf_counter() - t0
            slowest = max(slowest, dt)
            counts["over_2s"] += dt > 2.0
    print(f"{a.docs} documents (seed {a.seed}): " + ", ".join(f"{k} {v}" for k, v in counts.items())
          + f"; slowest {slowest:.2f} s")
    for s in shown[: a.show]:
        print("---\n" + s)


if __name__ == "__main__":
    main()
