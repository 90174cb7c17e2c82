"""Docs generated from the schema stay in step with it; README names what it must."""

import re
from pathlib import Path

from sdlrun.control.log import COLUMNS
from sdlrun.experiment.docgen import config_reference, empty_meanings, outputs_doc, schema_json

ROOT = Path(__file__).resolve().parent.parent


def test_config_reference_up_to_date():
    assert (ROOT / "docs" / "config.md").read_text() == config_reference(), "run: python -m sdlrun.experiment.docgen"


def test_schema_file_up_to_date():
    assert (ROOT / "docs" / "experiment.schema.json").read_text() == schema_json(), \
        "run: python -m sdlrun.experiment.docgen"


def test_every_config_key_has_a_meaning_and_types_read_as_types():
    assert empty_meanings() == []
    text = (ROOT / "docs" / "config.md").read_text()
    for noise in ("FieldInfo", "NoneType", "sdlrun.experiment.schema.", "typing.", "Annotated"):
        assert noise not in text, noise
    assert "| `joint_velocity_limits_rad_s` | `[float > 0] × 6` |" in text
    assert "| `count` | `int ≥ 1, ≤ 100000` | `1` |" in text
    assert "| `admittance` | [AdmittanceConfig](#controlleradmittance) |" in text
    assert "## `controller.admittance`" in text


def test_every_shipped_config_has_the_schema_header_and_validates():
    from sdlrun.experiment.loader import load_experiment

    for f in sorted((ROOT / "configs").rglob("*.yaml")):
        rel = Path("../" * (len(f.relative_to(ROOT / "configs").parts) - 1 + 1)) / "docs" / "experiment.schema.json"
        assert f.read_text().splitlines()[0] == f"# yaml-language-server: $schema={rel.as_posix()}", f
        load_experiment(f, [])
    assert "task: grasp" in (ROOT / "configs" / "smoke" / "vision.yaml").read_text()


def test_readme_has_the_two_commands_and_each_cli_command():
    text = (ROOT / "README.md").read_text()
    first_screen = "\n".join(text.splitlines()[:40])
    assert "make demo" in first_screen and "make test" in first_screen
    for cmd in ("sdlrun simulate", "sdlrun validate", "sdlrun schema", "sdlrun report", "sdlrun evaluate-vision"):
        assert cmd in text


def test_timeseries_columns_generated_from_the_log_fields():
    text = (ROOT / "docs" / "outputs.md").read_text()
    assert text == outputs_doc(text), "run: python -m sdlrun.experiment.docgen"
    for col in COLUMNS:
        m = re.fullmatch(r"([a-z]+)(\d)(_.+)", col)
        family = m and f"`{m[1]}1{m[3]}` … `{m[1]}6{m[3]}`"
        assert f"`{col}`" in text or (family and family in text), col
