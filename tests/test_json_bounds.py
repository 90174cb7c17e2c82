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


def test_an_image_whose_header_declares_too_many_pixels_is_refused_before_it_is_decoded(tmp_path):
    """A 300 kB PNG that declares 12 000 x 12 000 pixels (144 MP, a decompression bomb): OpenCV checks
    the header against sdlrun.MAX_IMAGE_PIXELS (set before it loads) and refuses it undecoded."""
    import struct
    import zlib

    import sdlrun
    from sdlrun.tasks.vision import pairs

    assert pairs.MAX_IMAGE_PIXELS == sdlrun.MAX_IMAGE_PIXELS
    w = h = 12_000
    raw = zlib.compress(b"\x00" * ((w + 1) * h), 9)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) + \
        chunk(b"IDAT", raw) + chunk(b"IEND", b"")
    f = tmp_path / "bomb.png"
    f.write_bytes(png)
    assert f.stat().st_size < 1_000_000
    assert pairs._image_problem(f) == ("not a readable image, or one whose header declares more than 100000000 "
                                       "pixels")
