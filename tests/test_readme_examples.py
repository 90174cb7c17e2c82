"""Every ``sdlrun`` example in the README's code blocks is a valid command as written.

Always (fast): each example parses (its options exist and take the values given), its config loads
with its ``--set`` overrides, and every input path it names exists (or is written by an earlier
example). With ``SDLRUN_README=1``: each example also *runs*, in order, in a scratch directory with
the repository's configs and data (a few minutes: this is how the README was checked, not CI).
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess

import click
import pytest
import typer.main

from sdlrun.cli import app
from tests.conftest import ROOT


def readme_examples() -> list[list[str]]:
    """The ``sdlrun ...`` lines of the README's ```bash blocks, as argument lists (comments dropped)."""
    out, inside = [], False
    for line in (ROOT / "README.md").read_text().splitlines():
        if line.startswith("```"):
            inside = line.strip() == "```bash"
            continue
        if inside and line.startswith("sdlrun "):
            out.append(shlex.split(line, comments=True)[1:])
    return out


EXAMPLES = readme_examples()


def test_the_readme_has_examples_of_every_command():
    assert {a[0] for a in EXAMPLES} == {"simulate", "evaluate-vision", "report", "validate", "schema", "import",
                                        "export"}


@pytest.mark.parametrize("args", EXAMPLES, ids=[" ".join(a)[:60] for a in EXAMPLES])
def test_readme_example_parses_and_its_inputs_exist(args):
    from sdlrun.experiment.loader import load_experiment

    cmd = typer.main.get_command(app)
    sub = cmd.get_command(click.Context(cmd), args[0])
    ctx = sub.make_context(args[0], list(args[1:]))  # raises on an unknown option or a bad value
    p = ctx.params
    written = {str(a[a.index(flag) + 1]) for a in EXAMPLES for flag in ("--out", "--save-frames", "--mcap")
               if flag in a}
    config = p.get("config") or p.get("configs")
    for c in (config if isinstance(config, list) else [config]):
        if c is not None and c.suffix in (".yaml", ".yml"):
            load_experiment(ROOT / c, list(p.get("overrides") or []))
        elif c is not None:
            assert (ROOT / c).exists(), c
    for key in ("pairs", "run_dirs", "resume", "recorded", "recordings", "run_dir"):
        v = p.get(key)
        for path in (v if isinstance(v, list) else [v] if v else []):
            assert (ROOT / path).exists() or str(path) in written, path


@pytest.mark.skipif(os.environ.get("SDLRUN_README") != "1", reason="runs every README example (minutes): "
                    "SDLRUN_README=1")
def test_every_readme_example_runs_as_written(tmp_path):
    for name in ("configs", "data", "docs"):
        os.symlink(ROOT / name, tmp_path / name)
    exe = shutil.which("sdlrun") or str(ROOT / ".venv" / "bin" / "sdlrun")
    for args in EXAMPLES:
        p = subprocess.run([exe, *args], cwd=tmp_path, capture_output=True, text=True, timeout=1800,
                           env={**os.environ, "PYTHONPATH": str(ROOT)})
        assert p.returncode == 0, (args, p.stdout[-2000:], p.stderr[-2000:])


def readme_python() -> list[str]:
    blocks, cur = [], None
    for line in (ROOT / "README.md").read_text().splitlines():
        if line.strip() == "```python":
            cur = []
        elif line.startswith("```") and cur is not None:
            blocks.append("\n".join(cur))
            cur = None
        elif cur is not None:
            cur.append(line)
    return blocks


def test_the_readme_python_example_runs_as_written(tmp_path, monkeypatch):
    blocks = readme_python()
    assert blocks, "the README shows the Python API"
    for name in ("configs", "data"):
        os.symlink(ROOT / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    for code in blocks:
        exec(compile(code, "README.md", "exec"), scope)  # noqa: S102 - the README's own example
    assert scope["run"].completion()["trials"] == 2
    assert (tmp_path / "results" / "nb" / "report" / "report.html").is_file()
