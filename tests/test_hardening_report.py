"""``sdlrun report`` refuses damaged runs with one line each, exit 2, and writes nothing (issue 18)."""

from __future__ import annotations

import json
import os
import re
import shutil

import numpy as np
import pytest

from sdlrun.cli import app
from tests.conftest import ROOT

HOLD = str(ROOT / "configs" / "smoke" / "hold_step.yaml")


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    from typer.testing import CliRunner

    r = CliRunner()
    base = tmp_path_factory.mktemp("good")
    res = r.invoke(app, ["simulate", HOLD, "--trials", "4", "--quiet", "--out", str(base / "hold"),
                         "--set", "effort.enabled=false", "--set", "output.plots=none"])
    assert res.exit_code == 0, res.output
    res = r.invoke(app, ["simulate", HOLD, "--trials", "1", "--quiet", "--out", str(base / "sweep"),
                         "--set", "effort.enabled=false", "--set", "output.plots=none",
                         "--sweep", "controller.admittance.B_d=40,60"])
    assert res.exit_code == 0, res.output
    res = r.invoke(app, ["evaluate-vision", str(ROOT / "configs" / "smoke" / "vision.yaml"), "--frames", "3",
                         "--out", str(base / "vision"), "--set", "vision.overlays=0"])
    assert res.exit_code == 0, res.output
    return base


def damaged(good, tmp_path, which: str, edit) -> object:
    d = tmp_path / which
    shutil.copytree(good / which, d)
    edit(d)
    return d


def _rewrite(f, fn):
    f.write_text(fn(f.read_text()))


CASES = {
    "manifest a list": ("hold", lambda d: (d / "manifest.json").write_text("[1, 2]"), "expected a JSON object"),
    "complete 'no'": ("hold", lambda d: _rewrite(d / "manifest.json", lambda t: t.replace('"complete": true',
                                                                                            '"complete": "no"')),
                      'complete is "no", not true'),
    "trial not an integer": ("hold", lambda d: _rewrite(d / "metrics.csv", lambda t: t.replace("\n1,", "\nx,", 1)),
                             "trial: 'x' is not an int value"),
    "metrics cut mid-row": ("hold", lambda d: _rewrite(d / "metrics.csv", lambda t: t[: t.rindex("\n", 0, -1) + 9]),
                            "ends mid-row (truncated)"),
    "partial header": ("hold", lambda d: _rewrite(d / "metrics.csv", lambda t: t.split("\n", 1)[0].rsplit(",", 3)[0]
                                                   + "\n" + t.split("\n", 1)[1]), "fields, the header has"),
    "a listed trial absent": ("hold", lambda d: shutil.rmtree(d / "trials" / "0002"),
                              "trials/0002: missing (metrics.csv lists trial 2)"),
    "fewer trials than the manifest": ("hold", lambda d: _rewrite(d / "manifest.json", lambda t: t.replace(
        '"trials": 4', '"trials": 5')), "4 trials, the manifest says 5"),
    "timeseries garbage": ("hold", lambda d: (d / "trials" / "0000" / "timeseries.csv").write_bytes(b"\x00\x01garbage"),
                           "not a timeseries.csv"),
    "timeseries truncated": ("hold", lambda d: _rewrite(d / "trials" / "0001" / "timeseries.csv", lambda t: t[:-7]),
                             "ends mid-row (truncated)"),
    "timing wrong columns": ("hold", lambda d: (d / "timing.csv").write_text("a,b\n1,2\n"), "missing column(s) trial"),
    "timing binary": ("hold", lambda d: (d / "timing.csv").write_bytes(b"\xff\xfe\x00"), "not UTF-8 text"),
    "frames text values": ("vision", lambda d: _rewrite(d / "frames.csv", lambda t: t.replace("\n0,", "\nzero,", 1)),
                           "frame: 'zero' is not an int value"),
    "sweep run_dir empty": ("sweep", lambda d: _rewrite(d / "sweep.csv", lambda t: t.replace("points/p000", "")),
                            "is not a point directory"),
    "sweep run_dir dot": ("sweep", lambda d: _rewrite(d / "sweep.csv", lambda t: t.replace("points/p000", ".")),
                          "is not a point directory"),
    # issue 29: what looked complete, or slipped past, or raised
    "timeseries cut at a row boundary": ("hold", lambda d: _rewrite(d / "trials/0001/timeseries.csv", lambda t: "".join(
        t.splitlines(keepends=True)[:100])), "bytes, the run wrote"),
    "metrics cut at a row boundary": ("hold", lambda d: _rewrite(d / "metrics.csv", lambda t: t.replace(
        t.splitlines(keepends=True)[-1], "")), "metrics.csv: 3 trials, the manifest says 4"),
    "summary cut at a row boundary": ("hold", lambda d: _rewrite(d / "summary.csv", lambda t: "".join(
        t.splitlines(keepends=True)[:3])), "summary.csv: "),
    "timeseries deleted": ("hold", lambda d: (d / "trials/0000/timeseries.csv").unlink(),
                           "timeseries.csv: missing (the run wrote"),
    "timeseries a FIFO": ("hold", lambda d: ((d / "trials/0000/timeseries.csv").unlink(),
                                             os.mkfifo(d / "trials/0000/timeseries.csv")), "not a regular file"),
    "a log that is a directory": ("hold", lambda d: ((d / "timing.csv").unlink(), (d / "timing.csv").mkdir()),
                                  "timing.csv: not a regular file"),
    "an extra trial directory": ("hold", lambda d: shutil.copytree(d / "trials/0000", d / "trials/0007"),
                                 "trials/0007: not one of metrics.csv's trials 0..3"),
    "trial inf": ("hold", lambda d: _rewrite(d / "metrics.csv", lambda t: t.replace("\n1,", "\ninf,", 1)),
                  "trial: 'inf' is not an int value"),
    "trial 1e400": ("hold", lambda d: _rewrite(d / "metrics.csv", lambda t: t.replace("\n1,", "\n1e400,", 1)),
                    "is not an int value"),
    "metrics NUL": ("hold", lambda d: _rewrite(d / "metrics.csv", lambda t: t.replace("\n1,", "\n1\x00,", 1)),
                    "a NUL byte"),
    "manifest warnings a number": ("hold", lambda d: _rewrite(d / "manifest.json", lambda t: t.replace(
        '"warnings": []', '"warnings": 10000000000000000000')), "warnings is 10000000000000000000, expected a list"),
    "manifest versions a list": ("hold", lambda d: _rewrite(d / "manifest.json", lambda t: t.replace(
        '"versions": {', '"versions": [1], "v": {')), "versions is [1], expected an object"),
    "result.json a symlink": ("hold", lambda d: ((d / "trials/0000/result.json").unlink(),
                                                 (d / "trials/0000/result.json").symlink_to("/etc/hostname")),
                              "result.json: a symbolic link, not a regular file"),
    "metrics.csv a symlink": ("hold", lambda d: ((d / "metrics.csv").rename(d / "m.csv"),
                                                 (d / "metrics.csv").symlink_to(d / "m.csv")),
                              "metrics.csv: a symbolic link, not a regular file"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_a_damaged_run_is_refused_with_one_line(runner, good, tmp_path, name):
    which, edit, needle = CASES[name]
    d = damaged(good, tmp_path, which, edit)
    out = tmp_path / "rep"
    res = runner.invoke(app, ["report", str(d), "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert needle in res.output, res.output
    assert not out.exists()


def test_the_same_run_given_twice_is_refused(runner, good, tmp_path):
    out = tmp_path / "rep"
    res = runner.invoke(app, ["report", str(good / "hold"), str(good / "hold" / "."), "--out", str(out)])
    assert res.exit_code == 2 and "given twice (the same run as" in res.output, res.output
    assert not out.exists()


def test_a_log_found_damaged_while_read_leaves_no_report_directory(runner, good, tmp_path):
    """A damaged log body (a cell of text, the size unchanged) is found while the figures are drawn:
    before ``out`` exists."""
    d = damaged(good, tmp_path, "hold", lambda d: _rewrite(d / "trials/0000/timeseries.csv", lambda t: t.replace(
        "\n0", "\nx", 1)))
    out = tmp_path / "rep"
    res = runner.invoke(app, ["report", str(d), "--out", str(out)])
    assert res.exit_code == 2 and "not a readable control log" in res.output, res.output
    assert not out.exists()


def test_an_overlay_that_links_out_of_the_run_is_refused_not_copied(runner, good, tmp_path):
    """Issue 29: an overlay symlinked to a root-only file was copied into report/figures and report.html."""
    def plant(d):
        (d / "overlays").mkdir(exist_ok=True)
        (d / "overlays" / "frame_0000.png").symlink_to("/etc/hostname")
    d = damaged(good, tmp_path, "vision", plant)
    out = tmp_path / "rep"
    res = runner.invoke(app, ["report", str(d), "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert "frame_0000.png: a symbolic link, not a regular file; refusing to read it" in res.output
    assert not out.exists()


def test_scene_boxes_are_checked_box_by_box(tmp_path):
    from sdlrun.rundir.checks import ReportInputError
    from sdlrun.rundir.trial_files import scene_boxes_of as _scene_boxes

    f = tmp_path / "scene.json"
    good_box = {"name": "book", "half_m": [0.1, 0.1, 0.1], "T_base": np.eye(4).tolist()}
    f.write_text(json.dumps({"boxes": [good_box]}))
    assert _scene_boxes(f)[0]["name"] == "book"
    for box, needle in (({k: v for k, v in good_box.items() if k != "name"}, "boxes[1]: name: missing or not text"),
                        ({**good_box, "half_m": [1, 2]}, "boxes[1]: half_m: expected 3 finite numbers"),
                        ({**good_box, "T_base": [[float("nan")] * 4] * 4}, "boxes[1]: T_base: expected 4 x 4"),
                        (5, "boxes[1]: not a mapping")):
        f.write_text(json.dumps({"boxes": [good_box, box]}))
        with pytest.raises(ReportInputError, match=re.escape(needle)):
            _scene_boxes(f)


def test_the_undamaged_runs_report(runner, good, tmp_path):
    res = runner.invoke(app, ["report", str(good / "hold"), str(good / "sweep"), str(good / "vision"),
                              "--out", str(tmp_path / "rep")])
    assert res.exit_code == 0, res.output


@pytest.mark.parametrize("text, needle", [("[1, 2]\n", "expected a mapping with table1 and table2"),
                                          ("table1: {a: {label: x}}\ntable2: {}\n", "needs label, unit"),
                                          ("table1: [\n", "not valid YAML")])
def test_a_malformed_reference_is_refused(runner, good, tmp_path, text, needle):
    ref = tmp_path / "ref.yaml"
    ref.write_text(text)
    res = runner.invoke(app, ["report", str(good / "hold"), "--reference", str(ref), "--out", str(tmp_path / "r")])
    assert res.exit_code == 2 and needle in res.output, res.output
    assert json.loads((good / "hold" / "manifest.json").read_text())["complete"] is True
