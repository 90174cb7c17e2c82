"""Real-time factor of a 10 s `hold` trial at 500 Hz beside bare stepSimulation of the same world.

Run:  .venv/bin/python benchmarks/bench_hold.py [--repeats 5] [--duration 10]
Prints medians over the repeats (the machines are shared and noisy) and the ratio
loop_rate / bare_rate measured in the same process, plus peak resident memory.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from pathlib import Path

import numpy as np

from sdlrun.control.loop import AdmittanceExecutor
from sdlrun.core.trajectory import HoldPose
from sdlrun.experiment.loader import load_experiment
from sdlrun.experiment.settings.control import control_settings
from sdlrun.experiment.settings.dynamics import force_profile
from sdlrun.experiment.settings.sim import world_spec
from sdlrun.robot.model import ArmModel
from sdlrun.sim.native import pb
from sdlrun.sim.world import World

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "hold_step.yaml"


def bare_rate(exp, steps: int) -> float:
    """Physics steps per second with the arm held by PyBullet's own (persistent) velocity motors."""
    with World(world_spec(exp)) as w:
        pb.setJointMotorControlArray(w.robot, w.arm_idx, pb.VELOCITY_CONTROL, targetVelocities=[0.0] * 6,
                                     forces=[500.0] * 6, physicsClientId=w.cid)
        for _ in range(50):
            w.step()
        t0 = time.perf_counter()
        for _ in range(steps):
            w.step()
        return steps / (time.perf_counter() - t0)


def loop_rate(exp, duration_s: float) -> tuple[float, str]:
    with World(world_spec(exp)) as w:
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
    args = ap.parse_args()
    exp = load_experiment(CONFIG, [f"sim.max_duration_s={args.duration}"])
    rate_hz = 1.0 / exp.sim.dt_s
    bare, loop = [], []
    for _ in range(args.repeats):
        bare.append(bare_rate(exp, int(args.duration * rate_hz)))
        r, outcome = loop_rate(exp, args.duration)
        loop.append(r)
    b, lp = statistics.median(bare), statistics.median(loop)
    print(f"config: {CONFIG.name}, {args.duration:g} s simulated at {exp.controller.rate_hz:g} Hz control, "
          f"physics dt {exp.sim.dt_s:g} s, outcome {outcome}, repeats {args.repeats}")
    print(f"bare stepSimulation : {b:9.0f} steps/s  = {b / rate_hz:6.1f}x real time (median)")
    print(f"full control loop   : {lp:9.0f} steps/s  = {lp / rate_hz:6.1f}x real time (median)")
    print(f"loop / bare         : {lp / b:.2f}")
    print(f"per step            : loop {1e6 / lp:.1f} us, physics {1e6 / b:.1f} us, glue {1e6 / lp - 1e6 / b:.1f} us")
    print(f"peak RSS            : {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
