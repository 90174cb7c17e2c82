"""``task: contact`` in PyBullet: the steady contact force against its closed form, the surface felt
through the simulated wrist sensor, the 2-point stability smoke, and the config's checks."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from sdlrun.cli import app
from sdlrun.core.dynamics.contact import closed_form_contact_force_N
from sdlrun.experiment.loader import ConfigError, experiment_from
from sdlrun.tasks.contact import run_contact_trial

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "contact.yaml"
QUICK = ["forces=[]", "contact.approach_s=1.0", "contact.press_s=2.0", "contact.retract_s=0.5",
         "sim.max_duration_s=3.5"]


@pytest.mark.parametrize("stiffness", [1000.0, 5000.0, 30000.0])
def test_steady_contact_force_is_the_closed_form_within_3_percent(tmp_path, stiffness):
    """K_d = 100 N/m in series with K_e, 5 cm beyond the surface: 4.55, 4.90 and 4.98 N."""
    exp = experiment_from(CONFIG, QUICK + [f"contact.stiffness_N_m={stiffness}"])
    r = run_contact_trial(exp, 0, 1, tmp_path, plots=False)
    m = r.metrics
    closed = closed_form_contact_force_N(100.0, stiffness, 0.05)
    assert r.outcome == "ok" and m["contact_force_closed_form_N"] == pytest.approx(closed)
    assert m["contact_force_N"] == pytest.approx(closed, rel=0.03)
    assert m["contact_force_engine_N"] == pytest.approx(m["contact_force_N"], rel=0.01)  # the sensor reads the engine
    assert m["contact_stable"] and m["predicted_stable"] and m["contact_settled"]
    # the min-jerk reference 10τ³ − 15τ⁴ + 6τ⁵ reaches the face (4 of its 9 cm) at τ = 0.4703 of the 1 s approach
    tau = np.linspace(0, 1, 100001)
    t_face = tau[np.searchsorted(10 * tau**3 - 15 * tau**4 + 6 * tau**5, 4 / 9)]
    assert t_face == pytest.approx(0.4703, abs=1e-3)
    assert m["time_to_contact_s"] == pytest.approx(t_face, abs=0.02)  # the tool tracks it to a few periods
    assert m["arm_mass_normal_kg"] == pytest.approx(3.7, abs=0.2)
    assert m["sensor_mass_kg"] == pytest.approx(1.1, abs=0.01)


def test_a_wall_and_a_push_during_the_press(tmp_path):
    """The wall ahead (normal −x): the same closed form; the person's push along +x during the press ends
    the steady window at its onset and the trial still completes."""
    exp = experiment_from(CONFIG, ["contact.surface=wall", "contact.approach_s=1.0", "contact.press_s=3.0",
                                   "contact.retract_s=0.5", "sim.max_duration_s=4.5", "forces.0.direction=+x",
                                   "forces.0.start_s=1.8"])
    r = run_contact_trial(exp, 0, 1, tmp_path, plots=True)
    m = r.metrics
    assert r.outcome == "ok"
    assert m["contact_force_N"] == pytest.approx(closed_form_contact_force_N(100.0, 5000.0, 0.05), rel=0.03)
    assert (tmp_path / "contact.png").stat().st_size > 10_000 and (tmp_path / "force.png").is_file()


def test_stability_smoke_sweep_writes_the_map_and_the_report_draws_it(tmp_path):
    out = tmp_path / "run"
    res = CliRunner().invoke(app, ["simulate", str(ROOT / "configs/smoke/contact_stability.yaml"), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "stability map: analytic and simulated verdicts agree on 2/2 points" in res.output
    s = pd.read_csv(out / "stability.csv")
    assert s.predicted_stable.tolist() == [True, False] and s.stable.tolist() == [True, False]
    assert s.margin.iloc[0] > 0.1 and s.margin.iloc[1] < -0.1 and s.outcome.tolist() == ["ok", "unstable"]
    rep = CliRunner().invoke(app, ["report", str(out), "--out", str(tmp_path / "rep")])
    assert rep.exit_code == 0, rep.output
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "## Stability map (contact_stability_smoke)" in md and "agree on 2/2 points" in md
    assert (tmp_path / "rep" / "figures" / "sweep0_stability.png").is_file()
    assert "Table II across the sweep" not in md  # a contact sweep has no interaction metrics


def test_contact_config_checks():
    with pytest.raises(ConfigError, match=r"contact\.press_s: .*exceeds sim\.max_duration_s = 5 s"):
        experiment_from(CONFIG, ["sim.max_duration_s=5"])
    with pytest.raises(ConfigError, match=r"forces\.0\.phase: phase press belongs to task: contact, not task: grasp"):
        experiment_from(CONFIG, ["task=grasp"])
    with pytest.raises(ConfigError, match=r"forces\.0\.phase: phase transit belongs to task: grasp, not task: contact"):
        experiment_from(CONFIG, ["forces.0.phase=transit"])
    with pytest.raises(ConfigError, match=r"contact\.steady_window_s: .*must fit in press_s"):
        experiment_from(CONFIG, ["contact.steady_window_s=5"])
