"""Real-time factor of a 10 s `hold` trial at 500 Hz beside bare stepping of the same world, per engine.

Run:  .venv/bin/python benchmarks/bench_hold.py [--repeats 5] [--duration 10] [--engine pybullet|mujoco|both]
Prints medians over the repeats (the machines are shared and noisy) and the ratio
loop_rate / bare_rate measured in the same process, plus peak resident memory; with ``both``, the
engines alternate within each repeat and the MuJoCo trial's wall time is given as a multiple of
PyBullet's. Bare stepping: PyBullet holds the arm with its own velocity motors; MuJoCo steps the
same model with gravity off and no commands (the arm rests), so both count the engine alone.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from pathlib import Path

import numpy as np

from sdlrun.control.loop import AdmittanceExecutor
from sdlrun.core.motion.trajectory import HoldPose
from sdlrun.experiment.loader import load_experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.dynamics import force_profile
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.robot.model import ArmModel
from sdlrun.sim.bullet.native import pb
from sdlrun.sim.engines import open_world

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "hold_step.yaml"


def bare_rate(exp, steps: int) -> float:
    """Physics steps per second of the engine alone (module docstring)."""
    with open_world(world_spec(exp)) as w:
        if exp.sim.engine == "pybullet":
            pb.setJointMotorControlArray(w.robot, w.arm_idx, pb.VELOCITY_CONTROL, targetVelocities=[0.0] * 6,
                                         forces=[500.0] * 6, physicsClientId=w.cid)
        else:
            w.model.opt.gravity[:] = 0.0
        for _ in range(50):
            w.step()
        t0 = time.perf_counter()
        for _ in range(steps):
            w.step()
        return steps / (time.perf_counter() - t0)


def loop_rate(exp, duration_s: float) -> tuple[float, str]:
    with open_world(world_spec(exp)) as w:
        arm = ArmModel(w.urdf)
        s = control_settings(exp)
        p, R = arm.fk(np.asarray(exp.robot.start_joints_rad, float))
        ex = AdmittanceExecutor(w, arm, s, seed=0)
        t0 = time.perf_counter()
        res = ex.run(HoldPose(p, R), force_profile(exp), duration_s)
        wall = time.perf_counter() - t0
    steps = res.steps + int(round(s.settle_s * s.rate_hz))
    return steps * s.substeps / wall, res.outcome


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--engine", choices=("pybullet", "mujoco", "both"), default="pybullet")
    args = ap.parse_args()
    engines = ("pybullet", "mujoco") if args.engine == "both" else (args.engine,)
    exps = {e: load_experiment(CONFIG, [f"sim.max_duration_s={args.duration}", f"sim.engine={e}"]) for e in engines}
    rate_hz = 1.0 / exps[engines[0]].sim.dt_s
    bare: dict[str, list[float]] = {e: [] for e in engines}
    loop: dict[str, list[float]] = {e: [] for e in engines}
    outcome = {}
    for _ in range(args.repeats):
        for e in engines:  # alternating, so both see the same machine load
            bare[e].append(bare_rate(exps[e], int(args.duration * rate_hz)))
            r, outcome[e] = loop_rate(exps[e], args.duration)
            loop[e].append(r)
    exp = exps[engines[0]]
    print(f"config: {CONFIG.name}, {args.duration:g} s simulated at {exp.controller.rate_hz:g} Hz control, "
          f"physics dt {exp.sim.dt_s:g} s, repeats {args.repeats}")
    for e in engines:
        b, lp = statistics.median(bare[e]), statistics.median(loop[e])
        print(f"{e}: outcome {outcome[e]}")
        print(f"  bare stepping     : {b:9.0f} steps/s  = {b / rate_hz:6.1f}x real time (median)")
        print(f"  full control loop : {lp:9.0f} steps/s  = {lp / rate_hz:6.1f}x real time (median)")
        print(f"  loop / bare       : {lp / b:.2f}")
        print(f"  per step          : loop {1e6 / lp:.1f} us, physics {1e6 / b:.1f} us, "
              f"glue {1e6 / lp - 1e6 / b:.1f} us")
    if len(engines) == 2:
        ratio = statistics.median(loop["pybullet"]) / statistics.median(loop["mujoco"])
        print(f"mujoco hold trial wall time / pybullet's: {ratio:.2f} (medians, same run)")
    print(f"peak RSS            : {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
