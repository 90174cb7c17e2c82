"""Faults of issue 29's adversarial pass, each a test that failed before its fix: a direction whose
norm overflowed, a doubled sign, a key swept twice or swept to no effect."""

import pytest

from sdlrun.cli import app
from sdlrun.experiment.sections.base import unit_direction
from tests.conftest import ROOT

HOLD = str(ROOT / "configs" / "smoke" / "hold_step.yaml")


def test_a_huge_direction_is_normalised_without_overflow():
    assert unit_direction([1e300, 1e300, 0.0]) == pytest.approx((2**-0.5, 2**-0.5, 0.0))
    with pytest.raises(ValueError, match="direction must be finite"):
        unit_direction([float("inf"), 0.0, 0.0])


@pytest.mark.parametrize("bad", ["+-y", "--y", "-+x", "++z"])
def test_one_sign_at_most(bad):
    with pytest.raises(ValueError, match="axis string must be one of x, y, z with an optional sign"):
        unit_direction(bad)


def test_a_huge_direction_validates_and_runs(runner, tmp_path):
    res = runner.invoke(app, ["simulate", HOLD, "--trials", "1", "--quiet", "--out", str(tmp_path / "r"),
                              "--set", "forces.0.direction=[1e300,1e300,0]", "--set", "output.plots=none",
                              "--set", "effort.enabled=false", "--set", "sim.max_duration_s=3"])
    assert res.exit_code == 0, res.output


@pytest.mark.parametrize("sweeps, needle", [
    (["controller.admittance.B_d=20,50", "controller.admittance.B_d=80"],
     "controller.admittance.B_d is swept twice; give its values once"),
    (["name=a,b"], "name: a sweep sets this for each point itself"),
    (["output.dir=/tmp/a,/tmp/b"], "output.dir: a sweep sets this for each point itself"),
    (["sweep.mode=zip,grid"], "sweep.mode: a sweep sets this for each point itself"),
])
def test_sweeps_that_would_silently_do_nothing_are_refused(runner, tmp_path, sweeps, needle):
    args = ["simulate", HOLD, "--out", str(tmp_path / "r")]
    for s in sweeps:
        args += ["--sweep", s]
    res = runner.invoke(app, args)
    assert res.exit_code == 2 and needle in res.output, res.output
    assert not (tmp_path / "r").exists()


def test_a_million_point_sweep_is_refused_before_it_expands(runner, tmp_path):
    """--sweep a=(1000 values) --sweep b=(1000 values) is a 10⁶-point grid: once it was expanded and
    validated point by point (607 MB after 90 s); now it is counted first and refused in one line."""
    a = ",".join(f"{20 + 0.01 * i:.2f}" for i in range(1000))
    b = ",".join(f"{1 + 0.01 * i:.2f}" for i in range(1000))
    out = tmp_path / "sw"
    res = runner.invoke(app, ["simulate", HOLD, "--out", str(out), "--sweep", f"controller.admittance.B_d={a}",
                              "--sweep", f"forces.0.magnitude_N={b}"])
    assert res.exit_code == 2 and not out.exists()
    assert res.output.strip().endswith("the sweep has 1000000 points, more than 10000 (each is a run directory); "
                                       "sweep fewer values or split it")


def test_validate_states_a_sweeps_point_count(runner):
    res = runner.invoke(app, ["validate", str(ROOT / "configs" / "sweep_gains.yaml")])
    assert res.exit_code == 0 and "(sweep: 9 points, each validated when simulate expands it)" in res.output
