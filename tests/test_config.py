"""Config loading: every shipped config validates; bad inputs give located one-line errors."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sdlrun.cli import app
from sdlrun.experiment.loader import ConfigError, load_experiment
from sdlrun.experiment.schema import Experiment

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = sorted((ROOT / "configs").rglob("*.yaml"))

GOOD = """\
name: t
task: hold
controller:
  rate_hz: 500
  admittance:
    M_d: 5.0
    B_d: 50.0
    K_d: 100.0
forces:
  - direction: -y
    magnitude_N: 12.0
    start_s: 1.0
    duration_s: 2.0
sim:
  dt_s: 0.002
  max_duration_s: 5.0
"""


@pytest.mark.parametrize("path", CONFIGS, ids=[str(p.relative_to(ROOT)) for p in CONFIGS])
def test_every_shipped_config_validates(path: Path):
    exp = load_experiment(path)
    assert exp.name


def test_shipped_configs_include_required_set():
    names = {str(p.relative_to(ROOT / "configs")) for p in CONFIGS}
    for need in ("paper_sim.yaml", "paper_experiment.yaml", "no_force.yaml", "hold_step.yaml"):
        assert need in names
    assert any(n.startswith("smoke/") for n in names)


def test_paper_cases_expressible():
    sim = load_experiment(ROOT / "configs/paper_sim.yaml")
    assert [(p.direction, p.magnitude_N, p.duration_s) for p in sim.forces] == [((0.0, -1.0, 0.0), 12.0, 2.0)]
    exp = load_experiment(ROOT / "configs/paper_experiment.yaml")
    assert [(p.direction[1], p.magnitude_N) for p in exp.forces] == [(1.0, 10.0), (-1.0, 18.0)]


def test_direction_vector_is_normalised(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(GOOD.replace("direction: -y", "direction: [3, 4, 0]"))
    exp = load_experiment(f)
    assert exp.forces[0].direction == pytest.approx((0.6, 0.8, 0.0))


def test_overrides_apply_and_parse_yaml_scalars(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(GOOD)
    exp = load_experiment(f, ["controller.admittance.B_d=[40, 41, 42]", "forces.0.magnitude_N=6", "seed=9"])
    assert exp.controller.admittance.B_d == (40.0, 41.0, 42.0)
    assert exp.forces[0].magnitude_N == 6.0 and exp.seed == 9


# (yaml text or None for GOOD, overrides, expected located fragment)
BAD = [
    ("wrong_type", GOOD.replace("M_d: 5.0", "M_d: heavy"), [], ":6:5: controller.admittance.M_d: "),
    ("negative_B", GOOD.replace("B_d: 50.0", "B_d: -3"), [], ":7:5: controller.admittance.B_d: eq14 requires B_d > 0"),
    ("negative_K", GOOD.replace("K_d: 100.0", "K_d: -1"), [],
     ":8:5: controller.admittance.K_d: eq14 requires K_d >= 0"),
    ("zero_M", GOOD.replace("M_d: 5.0", "M_d: 0"), [], ":6:5: controller.admittance.M_d: eq14 requires M_d > 0"),
    ("vector_B_negative", GOOD.replace("B_d: 50.0", "B_d: [50, -1, 50]"), [], ":7:5: controller.admittance.B_d: eq14"),
    ("vector_wrong_len", GOOD.replace("K_d: 100.0", "K_d: [1, 2]"), [],
     ":8:5: controller.admittance.K_d: too few items (got 2)"),
    ("unknown_key", GOOD.replace("  rate_hz: 500", "  rate_hz: 500\n  gainz: 3"), [],
     ":5:3: controller.gainz: unknown key 'gainz'"),
    ("misspelt_section", GOOD.replace("controller:", "controler:"), [],
     ":3:1: controler: unknown key 'controler'; did you mean 'controller'?"),
    ("pulse_past_end", GOOD.replace("max_duration_s: 5.0", "max_duration_s: 2.5"), [],
     ":13:5: forces.0.duration_s: pulse ends at 3 s, after sim.max_duration_s = 2.5 s"),
    ("zero_direction", GOOD.replace("direction: -y", "direction: [0, 0, 0]"), [],
     ":10:5: forces.0.direction: direction must be non-zero"),
    ("bad_axis", GOOD.replace("direction: -y", "direction: -w"), [], ":10:5: forces.0.direction: axis string"),
    ("negative_magnitude", GOOD.replace("magnitude_N: 12.0", "magnitude_N: -12"), [],
     ":11:5: forces.0.magnitude_N: Input should be greater than 0"),
    ("bad_shape", GOOD.replace("duration_s: 2.0", "duration_s: 2.0\n    shape: square"), [],
     ":14:5: forces.0.shape: Input should be 'step', 'ramp' or 'half_sine'"),
    ("rate_not_multiple", GOOD.replace("dt_s: 0.002", "dt_s: 0.003"), [],
     ":15:3: sim.dt_s: physics rate 1/sim.dt_s = 333.333 Hz must be an integer multiple"),
    ("unstable_rate", GOOD.replace("discretisation", "x")
     .replace("K_d: 100.0", "K_d: 100.0\n    discretisation: semi_implicit")
     .replace("rate_hz: 500", "rate_hz: 10").replace("M_d: 5.0", "M_d: 0.01").replace("dt_s: 0.002", "dt_s: 0.001"),
     [], ":4:3: controller.rate_hz: semi_implicit admittance update is unstable on axis x at 10 Hz"),
    ("task_gain_too_high", GOOD.replace("rate_hz: 500", "rate_hz: 500\n  task_gain_1_s: 400"), [],
     ":4:3: controller.rate_hz: task_gain_1_s = 400 is too high for 500 Hz"),
    ("wrong_task", GOOD.replace("task: hold", "task: dance"), [],
     ":2:1: task: Input should be 'grasp', 'hold' or 'contact'"),
    ("missing_name", GOOD.replace("name: t\n", ""), [], ":1:1: name: Field required"),
    ("bad_name_type", GOOD.replace("name: t", "name: [1]"), [], ":1:1: name: Input should be a valid string"),
    ("duplicate_key", GOOD + "seed: 1\nseed: 2\n", [], ":18:1: seed: duplicate key"),
    ("bad_set_path", GOOD, ["controller.admitance.B_d=3"],
     "--set controller.admitance.B_d: controller.admitance: unknown key 'admitance'; did you mean 'admittance'?"),
    ("bad_set_value", GOOD, ["controller.admittance.B_d=-3"],
     "--set controller.admittance.B_d: eq14"),
    ("bad_set_syntax", GOOD, ["controller.rate_hz"], "--set controller.rate_hz: expected KEY.PATH=VALUE"),
    ("set_into_scalar", GOOD + "seed: 3\n", ["seed.x=1"], "--set seed.x: seed is not a mapping"),
    ("near_far", GOOD + "camera: {near_m: 2.0, far_m: 1.0}\n", [],
     ":17:1: camera: far_m (1.0) must exceed near_m (2.0)"),
    ("trials_zero", GOOD + "trials: {count: 0}\n", [],
     ":17:10: trials.count: Input should be greater than or equal to 1"),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_inputs_exit_2_with_location(case, tmp_path, runner, monkeypatch):
    _, text, overrides, fragment = case
    monkeypatch.chdir(tmp_path)
    f = tmp_path / "c.yaml"
    f.write_text(text)
    args = ["simulate", str(f), "--out", str(tmp_path / "run")]
    for o in overrides:
        args += ["--set", o]
    before = sorted(p.name for p in tmp_path.iterdir())
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    assert fragment in res.output, res.output
    if not fragment.startswith("--set"):
        assert f"{f}:" in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


@pytest.mark.parametrize(
    "content,fragment",
    [
        (b"", "empty file"),
        (b"# only a comment\n", "empty file"),
        (b"name: [unclosed\n", "not valid YAML"),
        (b"- a\n- b\n", ":1:1: top level must be a mapping of experiment sections, got a list"),
        (b"42\n", "top level must be a mapping"),
        (b"name: \xff\xfe\n", "not UTF-8 text"),
    ],
)
def test_unreadable_files(content, fragment, tmp_path, runner):
    f = tmp_path / "c.yaml"
    f.write_bytes(content)
    res = runner.invoke(app, ["validate", str(f)])
    assert res.exit_code == 2
    assert fragment in res.output
    assert len([ln for ln in res.output.splitlines() if str(f) in ln]) == 1


def test_missing_file_and_directory(tmp_path, runner):
    res = runner.invoke(app, ["simulate", str(tmp_path / "nope.yaml")])
    assert res.exit_code == 2 and "nope.yaml: no such file" in res.output
    with pytest.raises(ConfigError, match="is a directory"):
        load_experiment(tmp_path)


def test_validate_directory_and_exit_codes(root, runner):
    res = runner.invoke(app, ["validate", str(root / "configs")])
    assert res.exit_code == 0, res.output
    assert res.output.count("ok ") == len(CONFIGS)


def test_all_problems_reported_at_once(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(GOOD.replace("B_d: 50.0", "B_d: -1").replace("controller:", "controller:\n  foo: 1"))
    with pytest.raises(ConfigError) as e:
        load_experiment(f)
    assert len(e.value.problems) == 2


def test_schema_export(tmp_path, runner):
    out = tmp_path / "s.json"
    res = runner.invoke(app, ["schema", "-o", str(out)])
    assert res.exit_code == 0
    schema = json.loads(out.read_text())
    assert schema["title"] == "sdlrun experiment" and schema["$schema"].startswith("https://json-schema.org/")
    assert "controller" in schema["properties"]
    adm = schema["$defs"]["AdmittanceConfig"]["properties"]
    assert adm["B_d"]["title"] == "B_d"  # the key itself, not "B D"
    # bounds that only a validator enforces (eq14) are visible to editors too
    assert adm["B_d"]["anyOf"][0] == {"exclusiveMinimum": 0, "type": "number"}
    assert adm["K_d"]["anyOf"][0] == {"minimum": 0, "type": "number"}
    pattern = schema["$defs"]["ForcePulse"]["properties"]["direction"]["anyOf"][0]["pattern"]
    assert re.fullmatch(pattern, "-y") and re.fullmatch(pattern, "random_horizontal")
    assert not re.fullmatch(pattern, "-q")
    res = runner.invoke(app, ["schema"])
    assert json.loads(res.output) == schema


def test_version(runner):
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output.startswith("sdlrun ")


def test_help_shows_examples(runner):
    for cmd in ("validate", "schema", "simulate", "evaluate-vision"):
        res = runner.invoke(app, [cmd, "--help"])
        assert res.exit_code == 0 and "Example:" in res.output


def test_resolved_round_trip():
    exp = load_experiment(ROOT / "configs/paper_sim.yaml")
    again = Experiment.model_validate(yaml.safe_load(yaml.safe_dump(exp.model_dump(mode="json"))))
    assert again == exp


yaml_scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                         st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))
keys = st.sampled_from(["name", "seed", "task", "controller", "admittance", "M_d", "B_d", "K_d", "forces",
                        "sim", "dt_s", "rate_hz", "direction", "trials", "count", "x", "camera"])
docs = st.recursive(yaml_scalars, lambda c: st.one_of(st.lists(c, max_size=4), st.dictionaries(keys, c, max_size=5)),
                    max_leaves=15)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(doc=docs)
def test_random_yaml_never_tracebacks(doc, tmp_path_factory):
    from typer.testing import CliRunner

    f = tmp_path_factory.mktemp("h") / "c.yaml"
    f.write_text(yaml.safe_dump(doc) if not (isinstance(doc, float) and math.isnan(doc)) else ".nan\n")
    res = CliRunner().invoke(app, ["validate", str(f)])
    assert res.exit_code in (0, 2), res.output
    assert res.exception is None or isinstance(res.exception, SystemExit)
    assert "Traceback" not in res.output


@settings(max_examples=40, deadline=None)
@given(text=st.text(max_size=80))
def test_random_text_never_tracebacks(text, tmp_path_factory):
    from typer.testing import CliRunner

    f = tmp_path_factory.mktemp("t") / "c.yaml"
    f.write_text(text)
    res = CliRunner().invoke(app, ["validate", str(f)])
    assert res.exit_code in (0, 2)
    assert res.exception is None or isinstance(res.exception, SystemExit)
