import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parent.parent
# MuJoCo picks its OpenGL platform when first imported (any test module may import it first)
os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture
def root() -> Path:
    return ROOT


def report_markdown(runner: CliRunner, runs, out: Path) -> str:
    """``sdlrun report RUN... --out out`` (asserted to succeed); its report.md."""
    from sdlrun.cli import app

    res = runner.invoke(app, ["report", *[str(r) for r in runs], "--out", str(out)])
    assert res.exit_code == 0, res.output
    return (out / "report.md").read_text()
