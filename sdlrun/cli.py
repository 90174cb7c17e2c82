"""sdlrun command line (Typer). Parsing and exit codes only: 0 ok, 1 a run failed, 2 bad usage/config."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperCommand, TyperGroup

from sdlrun import __version__
from sdlrun.choices import Executor
from sdlrun.errors import InputProblems


def _no_flag_placeholders(cmd) -> None:
    """Typer's own flags (--help, --install-completion, --show-completion) print a ``<bool>`` value
    placeholder; a flag takes no value, so show none (as sdlrun's own flags do, via FLAG)."""
    for p in cmd.params:
        if getattr(p, "is_flag", False) and p.metavar is None:
            p.metavar = ""


class _QuietHelpFlag:
    """Mixin: the --help option without a value placeholder."""

    def get_help_option(self, ctx):
        opt = super().get_help_option(ctx)
        if opt is not None and opt.metavar is None:
            opt.metavar = ""
        return opt


class _Command(_QuietHelpFlag, TyperCommand):
    pass


class _Group(_QuietHelpFlag, TyperGroup):
    def get_params(self, ctx):  # the completion flags are appended after the group is built
        _no_flag_placeholders(self)
        return super().get_params(ctx)


app = typer.Typer(
    cls=_Group,
    name="sdlrun",
    help="Experiment runner for compliant, vision-guided manipulation (UR5e, admittance control, RRT*).",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
)

EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_CONFIG = 0, 1, 2

SetOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="KEY=VALUE",
        help="Override a config value, e.g. --set controller.admittance.B_d=40 (repeatable).",
    ),
]
VisionSetOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--set", metavar="KEY=VALUE", help="Override a config value, e.g. --set vision.detector=orb (repeatable)."
    ),
]
#: a flag's help shows no value placeholder
FLAG = ""


def _version(value: bool) -> None:
    if value:
        typer.echo(f"sdlrun {__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, metavar=FLAG, help="Print the version and exit."),
    ] = False,
) -> None:
    """sdlrun: simulate, evaluate-vision, report, validate, schema."""


def _fail_config(err: InputProblems) -> None:
    """Print one line per problem and exit 2."""
    for line in err.problems:
        typer.echo(line, err=True)
    raise typer.Exit(EXIT_BAD_CONFIG)


def _track(uri: str, exp, summary, points) -> str:
    """Log the finished run (or sweep) to MLflow; its run id."""
    import pandas as pd

    from sdlrun.campaign.tracking import log_run, log_sweep

    if points:
        subs = [
            (
                summary.run_dir / "points" / p.dirname,
                p.exp,
                pd.read_csv(summary.run_dir / "points" / p.dirname / "metrics.csv"),
            )
            for p in points
        ]
        return log_sweep(uri, summary.run_dir, exp, subs)
    return log_run(uri, summary.run_dir, exp, summary.metrics, summary.completion())


def _no_display() -> str | None:
    """Why the PyBullet GUI cannot open here (None: it can try)."""
    import os
    import sys

    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return (
            "--gui needs a display, and DISPLAY is not set: run without --gui (results are the same), or under "
            "a virtual display (xvfb-run sdlrun simulate ... --gui)"
        )
    return None


def _echo_summary(summary) -> None:
    """A one-row summary frame as ``name  value`` lines: counts as integers, the rest to 3 decimals."""
    width = max(len(str(c)) for c in summary.columns)
    for c in summary.columns:
        v = summary[c].iloc[0]
        text = str(int(v)) if summary[c].dtype.kind in "iu" else "n/a" if v != v else f"{v:.3f}" \
            if summary[c].dtype.kind == "f" else str(v)
        typer.echo(f"{c:<{width}}  {text}")


def _config_files(paths: list[Path]) -> list[Path]:
    files: list[Path] = []
    for p in paths:
        if p.is_dir():
            found = sorted(q for q in p.rglob("*") if q.suffix in (".yaml", ".yml") and q.is_file())
            files.extend(found)
        else:
            files.append(p)
    return files


@app.command(cls=_Command)
def validate(
    configs: Annotated[
        list[Path], typer.Argument(metavar="CONFIG_OR_DIR...", help="YAML files or directories (searched recursively).")
    ],
    overrides: SetOpt = None,
) -> None:
    """Validate experiment files; print one line per problem.

    Example: sdlrun validate configs/
    """
    from sdlrun.experiment.loader import ConfigError, load_experiment  # lazy: --help stays fast

    files = _config_files(configs)
    if not files:
        typer.echo(f"{', '.join(map(str, configs))}: no YAML files found", err=True)
        raise typer.Exit(EXIT_BAD_CONFIG) from None
    bad = 0
    for f in files:
        try:
            load_experiment(f, overrides or [])
        except ConfigError as e:
            bad += 1
            for line in e.problems:
                typer.echo(line, err=True)
        else:
            typer.echo(f"ok {f}")
    if bad:
        typer.echo(f"{bad} of {len(files)} file(s) invalid", err=True)
        raise typer.Exit(EXIT_BAD_CONFIG) from None


@app.command(cls=_Command)
def schema(
    out: Annotated[
        Path | None, typer.Option("-o", "--out", metavar="FILE", help="Write the JSON Schema to this file.")
    ] = None,
) -> None:
    """Print (or write) the JSON Schema of an experiment, for editor completion.

    Example: sdlrun schema -o experiment.schema.json, then put
    "# yaml-language-server: $schema=experiment.schema.json" at the top of a config.
    """
    from sdlrun.experiment.docgen import schema_json
    from sdlrun.rundir.directory import write_atomic

    text = schema_json()
    if out is not None and (out.is_dir() or (out.parent.exists() and not out.parent.is_dir())):
        typer.echo(f"{out}: {'is a directory' if out.is_dir() else 'is under a file'}; give a file path", err=True)
        raise typer.Exit(EXIT_BAD_CONFIG)
    if out is None:
        typer.echo(text, nl=False)
    else:
        write_atomic(out, text)
        typer.echo(f"wrote {out}")


@app.command(cls=_Command)
def simulate(
    config: Annotated[
        Path | None, typer.Argument(metavar="CONFIG", help="Experiment YAML file (omit with --resume).")
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", metavar="DIR", help="Run directory (default results/<name>/<time>).")
    ] = None,
    overrides: SetOpt = None,
    trials: Annotated[int | None, typer.Option("--trials", min=1, metavar="N", help="Override trials.count.")] = None,
    seed: Annotated[int | None, typer.Option("--seed", min=0, metavar="S", help="Override the run seed.")] = None,
    gui: Annotated[bool, typer.Option("--gui", metavar=FLAG, help="Open the PyBullet GUI (needs a display).")] = False,
    quiet: Annotated[
        bool, typer.Option("--quiet", metavar=FLAG, help="Print only the summary and the run directory.")
    ] = False,
    verbose: Annotated[bool, typer.Option("--verbose", metavar=FLAG, help="Also print one row per trial.")] = False,
    as_json: Annotated[
        bool,
        typer.Option("--json", metavar=FLAG, help="Print the summary as JSON on stdout (everything else on stderr)."),
    ] = False,
    workers: Annotated[int, typer.Option("--workers", min=1, metavar="N", help="Local worker processes.")] = 1,
    executor: Annotated[
        Executor, typer.Option("--executor", metavar="local|ray", help="local (this process or a process pool) or ray.")
    ] = Executor.LOCAL,
    address: Annotated[
        str | None,
        typer.Option("--address", metavar="HOST:PORT", help="Ray cluster address (default: start a local one)."),
    ] = None,
    resume: Annotated[
        Path | None, typer.Option("--resume", metavar="RUN_DIR", help="Complete an interrupted run directory.")
    ] = None,
    mlflow: Annotated[
        str | None,
        typer.Option(
            "--mlflow", metavar="URI", help="Log the run to MLflow at this tracking URI (e.g. sqlite:///mlruns.db)."
        ),
    ] = None,
    force: Annotated[
        bool,
        typer.Option(
            "--force",
            metavar=FLAG,
            help="With --resume: resume even if config.resolved.yaml was edited since the start.",
        ),
    ] = False,
    sweep: Annotated[
        list[str] | None,
        typer.Option(
            "--sweep",
            metavar="KEY=V1,V2",
            help="Sweep a config path, e.g. --sweep controller.admittance.B_d=20,50,80 (repeatable: grid)",
        ),
    ] = None,
) -> None:
    """Run an experiment's trials in simulation and write a run directory.

    Example: sdlrun simulate configs/hold_step.yaml --trials 1 --set forces.0.magnitude_N=6
    Campaigns: --workers 2, --executor ray, --sweep path=v1,v2, --resume RUN_DIR.
    """
    from sdlrun.campaign.executors import ExecutorUnavailable
    from sdlrun.campaign.progress import make_progress
    from sdlrun.experiment.loader import ConfigError, load_experiment  # lazy: --help stays fast

    extra = list(overrides or [])
    if trials is not None:
        extra.append(f"trials.count={trials}")
    if seed is not None:
        extra.append(f"seed={seed}")
    if gui:
        no_display = _no_display()
        if no_display:
            typer.echo(no_display, err=True)
            raise typer.Exit(EXIT_BAD_CONFIG)
        extra.append("sim.gui=true")
    if resume is not None:
        if config is not None or extra or sweep:
            typer.echo(
                "--resume takes only the run directory (its config.resolved.yaml); drop CONFIG, --set, "
                "--trials, --seed, --sweep",
                err=True,
            )
            raise typer.Exit(EXIT_BAD_CONFIG)
        config, out = resume / "config.resolved.yaml", resume
        if not config.is_file():
            typer.echo(f"{config}: missing (not an sdlrun run directory)", err=True)
            raise typer.Exit(EXIT_BAD_CONFIG)
        from sdlrun.rundir.directory import OutputDirError, read_manifest

        try:  # a sweep resumes as the sweep it was (its --sweep strings are in the manifest)
            recorded = read_manifest(resume).get("sweep")
        except OutputDirError as e:
            _fail_config(e)
        if isinstance(recorded, dict) and isinstance(recorded.get("cli_sweep"), list):
            sweep = [str(s) for s in recorded["cli_sweep"]]
    if config is None:
        typer.echo("missing CONFIG (or --resume RUN_DIR)", err=True)
        raise typer.Exit(EXIT_BAD_CONFIG)
    from sdlrun.campaign.sweep import SweepError, expand_sweep

    try:
        exp = load_experiment(config, extra)
        points = expand_sweep(config, extra, list(sweep or []), exp)
    except ConfigError as e:
        _fail_config(e)
    except SweepError as e:
        _fail_config(e)
    opts = {"executor": executor, "workers": workers, "address": address, "resume": resume is not None, "force": force}
    mlflow_uri = mlflow or exp.output.mlflow_uri
    if mlflow_uri:
        from sdlrun.campaign.tracking import MlflowUnavailable, check_mlflow

        try:
            check_mlflow(mlflow_uri)
        except MlflowUnavailable as e:
            typer.echo(str(e), err=True)
            raise typer.Exit(EXIT_BAD_CONFIG) from None

    def say(text: str) -> None:
        typer.echo(text, err=as_json)

    progress = make_progress(quiet, say, to_stderr=as_json)
    try:
        if points:
            from sdlrun.campaign.sweep import run_sweep

            summary = run_sweep(exp, points, out, progress, None if quiet else say, cli_sweep=list(sweep or []), **opts)
        else:
            from sdlrun.campaign.runner import run_experiment

            summary = run_experiment(exp, out_dir=out, echo=None if quiet else say, progress=progress, **opts)
    except ExecutorUnavailable as e:
        typer.echo(str(e), err=True)
        raise typer.Exit(EXIT_BAD_CONFIG) from None
    except InputProblems as e:  # the run directory: a file, read-only, in use, an edited config on resume
        _fail_config(e)
    if mlflow_uri:
        say(f"mlflow: run {_track(mlflow_uri, exp, summary, points)} at {mlflow_uri}")
    if as_json:
        typer.echo(summary.to_json())
    else:
        typer.echo(summary.table(verbose))
        typer.echo(f"results: {summary.run_dir}")
    if summary.failed_runs:
        raise typer.Exit(EXIT_RUN_FAILED)


@app.command("evaluate-vision", cls=_Command)
def evaluate_vision(
    config: Annotated[
        Path, typer.Argument(metavar="CONFIG", help="Experiment YAML file (its vision, camera, object sections).")
    ],
    frames: Annotated[int | None, typer.Option("--frames", min=1, metavar="N", help="Override vision.frames.")] = None,
    out: Annotated[
        Path | None, typer.Option("--out", metavar="DIR", help="Run directory (default results/<name>/<time>).")
    ] = None,
    overrides: VisionSetOpt = None,
    pairs: Annotated[
        Path | None,
        typer.Option(
            "--pairs",
            metavar="DIR",
            help="Directory with pairs.csv (template, scene, H[, points]): stages 1-3 on real image pairs.",
        ),
    ] = None,
    allow_absolute: Annotated[
        bool,
        typer.Option(
            "--allow-absolute-paths",
            metavar=FLAG,
            help="With --pairs or --recorded: let pairs.csv / frames.csv name files outside the directory.",
        ),
    ] = False,
    recorded: Annotated[
        Path | None,
        typer.Option(
            "--recorded",
            metavar="DIR",
            help="Recorded RGB-D frames (camera_info.yaml, frames.csv, "
            "colour, depth; docs/vision.md) instead of rendered ones.",
        ),
    ] = None,
    save_frames: Annotated[
        Path | None,
        typer.Option("--save-frames", metavar="DIR", help="Also write the rendered frames in the --recorded format."),
    ] = None,
) -> None:
    """Render seeded RGB-D frames (positives and negatives), run detection and pose, score against truth.

    Example: sdlrun evaluate-vision configs/smoke/vision.yaml --frames 12
    With --pairs DIR: homography on image pairs with known H (pairs.csv, pairs_summary.csv).
    With --recorded DIR: detection and pose on a camera's recorded RGB-D frames (docs/vision.md).
    """
    from sdlrun.api import evaluate_vision as run  # lazy: --help stays fast

    try:
        res = run(config, list(overrides or []), out, frames, pairs, recorded, save_frames, allow_absolute)
    except InputProblems as e:  # the config, the inputs, the run directory
        _fail_config(e)
    _echo_summary(res.summary)
    typer.echo(f"results: {res.run_dir}")


@app.command(cls=_Command)
def report(
    run_dirs: Annotated[
        list[Path], typer.Argument(metavar="RUN_DIR...", help="Run directories of simulate and/or evaluate-vision.")
    ],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="DIR",
            help="Output directory (default RUN_DIR/report for one run, else results/report/<time>).",
        ),
    ] = None,
    reference: Annotated[
        Path | None,
        typer.Option("--reference", metavar="FILE", help="Paper figures YAML (default data/paper_reference.yaml)."),
    ] = None,
) -> None:
    """Aggregate runs into report.md, a self-contained report.html, summary.csv and failures.csv.

    Example: sdlrun report results/paper_sim/20261213T030000Z results/smoke_vision/20261213T031000Z
    """
    from sdlrun.api import report as make_report

    try:
        written = make_report(run_dirs, out, reference)
    except InputProblems as e:  # runs, reference or --out refused; or a trial log found damaged while read
        _fail_config(e)
    out = written.out
    figures = sum(1 for p in written.files if p.parent.name == "figures" and p.suffix == ".png")
    typer.echo(
        f"report: {out / 'report.md'}, {out / 'report.html'}, {out / 'summary.csv'}, {out / 'failures.csv'} "
        f"({figures} figure(s))"
    )


if __name__ == "__main__":
    app()
