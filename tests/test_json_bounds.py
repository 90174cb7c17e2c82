"""Run files parsed with a nesting bound (issue 44, item 3): a result.json, manifest.json or
scene.json nested past the bound is one located line and exit 2 — it was a RecursionError traceback
from deep inside the JSON parser."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from sdlrun.cli import app
from sdlrun.rundir.safe_files import MAX_JSON_DEPTH, JsonTooDeep, loads_bounded
from tests.conftest import ROOT

HOLD = ROOT / "configs" / "smoke" / "hold_step.yaml"


def test_the_bound_counts_brackets_outside_strings_only():
    assert loads_bounded('{"a": "[[[[[[[[[["}', max_depth=2) == {"a": "[[[[[[[[[["}
    assert loads_bounded("[" * MAX_JSON_DEPTH + "]" * MAX_JSON_DEPTH) is not None
    with pytest.raises(JsonTooDeep, match=f"nested deeper than {MAX_JSON_DEPTH} levels"):
        loads_bounded("[" * (MAX_JSON_DEPTH + 1) + "]" * (MAX_JSON_DEPTH + 1))
    assert loads_bounded('{"a": "\\\\"}') == {"a": "\\"}  # an escaped backslash ends the string


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("nest") / "run"
    res = CliRunner().invoke(app, ["simulate", str(HOLD), "--out", str(out), "--quiet", "effort.enabled=false",
                                   "output.plots=none"])
    assert res.exit_code == 0, res.output
    return out


@pytest.mark.parametrize("name", ["trials/0000/result.json", "manifest.json"])
def test_a_deeply_nested_run_file_is_one_line_and_exit_2(run, tmp_path, name):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(run, bad)
    (bad / name).write_text("[" * 200_000 + "]" * 200_000)
    res = CliRunner().invoke(app, ["report", str(bad), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 2, res.output
    assert f"nested deeper than {MAX_JSON_DEPTH} levels" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "rep").exists()
