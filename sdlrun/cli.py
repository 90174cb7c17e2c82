"""sdlrun command line (Typer). Parsing and exit codes only: 0 ok, 1 a run failed, 2 bad usage/config."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperCommand, TyperGroup

from sdlrun import __version__
from sdlrun import cli_options as O
from sdlrun.choices import Executor
from sdlrun.cli_options import FLAG
from sdlrun.cli_output import echo_summary, json_out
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


#: a bare config override as Hydra users type it: ``controller.admittance.B_d=20``
_KEY = r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*"
_BARE_OVERRIDE = re.compile(rf"^(\+?{_KEY}=|~{_KEY}$)")  # key=v, +key=v, ~key


def bare_overrides_as_set(args: list[str], value_options: set[str]) -> list[str]:
    """``args`` with each bare ``KEY=VALUE`` argument (not an option's value, not an existing file,
    not after ``--``) turned into ``--set KEY=VALUE``: an override typed as Hydra users do."""
    out: list[str] = []
    takes_value = ended = False
    for a in args:
        if ended or takes_value:
            out.append(a)
            takes_value = False
        elif a == "--":
            out.append(a)
            ended = True
        elif a.startswith("-"):
            out.append(a)
            takes_value = a in value_options  # --opt=value carries its value
        elif _BARE_OVERRIDE.match(a) and not Path(a).exists():
            out += ["--set", a]
        else:
            out.append(a)
    return out


class _Command(_QuietHelpFlag, TyperCommand):
    def parse_args(self, ctx, args):
        """A command that takes ``--set`` also takes its overrides bare (``KEY=VALUE``)."""
        names = {n for p in self.params if getattr(p, "opts", None) and not getattr(p, "is_flag", True)
                 for n in (*p.opts, *p.secondary_opts)}
        if "--set" in names:
            args = bare_overrides_as_set(list(args), names)
        return super().parse_args(ctx, args)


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
EXIT_INTERRUPTED = 130  # Ctrl-C, as a shell reports SIGINT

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
    """sdlrun: simulate, evaluate-vision, report, validate, schema, import, export."""


def _fail_config(err: InputProblems) -> None:
    """Print one line per problem and exit 2."""
    for line in err.problems:
        typer.echo(line, err=True)
    raise typer.Exit(EXIT_BAD_CONFIG)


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
    configs: O.ConfigsArg,
    overrides: O.SetOpt = None,
    show: O.PrintConfig = False,
) -> None:
    """Validate experiment files; print one line per problem (--print: the composed config too).

    Example: sdlrun validate configs/; sdlrun validate configs/hold_step.yaml controller.admittance.B_d=20 --print
    """
    from sdlrun.experiment.loader import ConfigError, load_experiment  # lazy: --help stays fast

    files = _config_files(configs)
    if not files:
        typer.echo(f"{', '.join(map(str, configs))}: no YAML files found", err=True)
        raise typer.Exit(EXIT_BAD_CONFIG) from None
    bad = 0
    for f in files:
        try:
            exp = load_experiment(f, overrides or [])
        except ConfigError as e:
            bad += 1
            for line in e.problems:
                typer.echo(line, err=True)
            continue
        if show:
            from sdlrun.rundir.directory import experiment_yaml

            typer.echo(f"# {f}" + (f" with {' '.join(overrides)}" if overrides else "") + "\n" + experiment_yaml(exp))
        if exp.sweep is None:
            typer.echo(f"ok {f}")
            continue
        from sdlrun.campaign.sweep import MAX_SWEEP_POINTS, sweep_size

        n = sweep_size(exp)
        if n > MAX_SWEEP_POINTS:
            bad += 1
            typer.echo(f"{f}: sweep: {n} points, more than {MAX_SWEEP_POINTS} (each is a run directory)", err=True)
        else:
            typer.echo(f"ok {f} (sweep: {n} points, each validated when simulate expands it)")
    if bad:
        typer.echo(f"{bad} of {len(files)} file(s) invalid", err=True)
        raise typer.Exit(EXIT_BAD_CONFIG) from None


@app.command(cls=_Command)
def schema(
    out: O.SchemaOut = None,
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
    config: O.SimConfigArg = None,
    out: O.RunOut = None,
    overrides: O.SetOpt = None,
    trials: O.Trials = None,
    seed: O.Seed = None,
    gui: O.Gui = False,
    quiet: O.Quiet = False,
    verbose: O.Verbose = False,
    as_json: O.AsJson = False,
    workers: O.Workers = 1,
    executor: O.ExecutorOpt = Executor.LOCAL,
    address: O.Address = None,
    resume: O.Resume = None,
    mlflow: O.Mlflow = None,
    force: O.Force = False,
    sweep: O.Sweep = None,
) -> None:
    """Run an experiment's trials in simulation and write a run directory.

    Example: sdlrun simulate configs/hold_step.yaml --trials 1 --set forces.0.magnitude_N=6
    Campaigns: --workers 2, --executor ray, --sweep path=v1,v2, --resume RUN_DIR.
    """
    from sdlrun.api import simulate as run  # lazy: --help stays fast
    from sdlrun.campaign.executors import ExecutorUnavailable
    from sdlrun.campaign.progress import make_progress

    if gui and _no_display():
        typer.echo(_no_display(), err=True)
        raise typer.Exit(EXIT_BAD_CONFIG)

    def say(text: str) -> None:
        typer.echo(text, err=as_json)

    try:
        res = run(config=config, overrides=overrides or [], out=out, trials=trials, seed=seed, workers=workers,
                  executor=executor, address=address, echo=None if quiet else say, mlflow_uri=mlflow, resume=resume,
                  force=force, sweep=sweep or [], gui=gui, progress=make_progress(quiet, say, to_stderr=as_json))
    except ExecutorUnavailable as e:
        _fail_config(InputProblems([str(e)]))
    except InputProblems as e:  # the config, the sweep, MLflow, the run directory (a file, read-only, in use)
        _fail_config(e)
    except KeyboardInterrupt:  # the run said where it is and how to resume (to stderr with --json)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    if res.mlflow_run_id:
        say(f"mlflow: run {res.mlflow_run_id} at {res.mlflow_uri}")
    typer.echo(res.result.to_json() if as_json else f"{res.result.table(verbose)}\nresults: {res.run_dir}")
    if res.failed_runs:
        raise typer.Exit(EXIT_RUN_FAILED)


@app.command("evaluate-vision", cls=_Command)
def evaluate_vision(
    config: O.VisionConfigArg,
    frames: O.Frames = None,
    out: O.RunOut = None,
    overrides: O.VisionSetOpt = None,
    pairs: O.Pairs = None,
    allow_absolute: O.AllowAbsolute = False,
    recorded: O.Recorded = None,
    save_frames: O.SaveFrames = None,
    color_topic: O.ColorTopic = "/camera/color/image_raw",
    depth_topic: O.DepthTopic = "/camera/aligned_depth_to_color/image_raw",
    info_topic: O.InfoTopic = "/camera/color/camera_info",
    quiet: O.Quiet = False,
    as_json: O.AsJson = False,
) -> None:
    """Render seeded RGB-D frames (positives and negatives), run detection and pose, score against truth.

    Example: sdlrun evaluate-vision configs/smoke/vision.yaml --frames 12
    With --pairs DIR: homography on image pairs with known H (pairs.csv, pairs_summary.csv).
    With --recorded DIR: detection and pose on a camera's recorded RGB-D frames (docs/vision.md);
    with --recorded BAG: on a ROS bag's colour, aligned depth and camera_info topics (docs/ros2.md).
    """
    from sdlrun.api import evaluate_vision as run  # lazy: --help stays fast

    try:
        res = run(config=config, overrides=list(overrides or []), out=out, frames=frames, pairs=pairs,
                  recorded=recorded, save_frames=save_frames, allow_absolute_paths=allow_absolute,
                  camera_topics=(color_topic, depth_topic, info_topic))
    except InputProblems as e:  # the config, the inputs, the run directory
        _fail_config(e)
    if as_json:
        json_out({"run_dir": res.run_dir, "summary": res.summary.iloc[0].to_dict() if len(res.summary) else {}})
        return
    if not quiet:
        echo_summary(res.summary)
    typer.echo(f"results: {res.run_dir}")


@app.command(cls=_Command)
def report(
    run_dirs: O.RunDirsArg,
    out: O.ReportOut = None,
    reference: O.Reference = None,
    as_json: O.AsJson = False,
) -> None:
    """Aggregate runs into report.md, a self-contained report.html, report.tex (its tables), summary.csv
    and failures.csv.

    Example: sdlrun report results/paper_sim/20261213T030000Z results/smoke_vision/20261213T031000Z
    """
    from sdlrun.api import report as make_report

    try:
        written = make_report(run_dirs=run_dirs, out=out, reference=reference)
    except InputProblems as e:  # runs, reference or --out refused; or a trial log found damaged while read
        _fail_config(e)
    out = written.out
    figures = sum(1 for p in written.files if p.parent.name == "figures" and p.suffix == ".png")
    names = [n for n in ("report.md", "report.html", "report.tex", "summary.csv", "failures.csv")
             if (out / n).is_file()]
    if as_json:
        json_out({"out": out, "files": [out / n for n in names], "figures": figures,
                    "summary": written.summary.to_dict(orient="records")})
        return
    typer.echo(f"report: {', '.join(str(out / n) for n in names)} ({figures} figure(s))")


@app.command("import", cls=_Command)
def import_(
    recordings: O.RecordingsArg,
    config: O.ImportConfig,
    overrides: O.SetOpt = None,
    wrench_topic: O.WrenchTopic = "/force_torque_sensor_broadcaster/wrench",
    tf: O.TfPair = "base:tool0",
    pose_topic: O.PoseTopic = None,
    reference_topic: O.ReferenceTopic = None,
    joint_states_topic: O.JointStatesTopic = None,
    reaction: O.Reaction = False,
    tare_s: O.TareS = 0.25,
    out: O.RunOut = None,
    quiet: O.Quiet = False,
    as_json: O.AsJson = False,
) -> None:
    """Score a real arm's recordings (ROS 2 bags, MCAP, ur_rtde CSV) as a run directory beside simulation.

    Example: sdlrun import data/sample_recordings/ur_rtde_push.csv --config configs/hold_step.yaml
    (a bag: sdlrun import BAG.mcap --config configs/hold_step.yaml --wrench-topic /ft/wrench --tf base:tool0)
    """
    from sdlrun.api import import_recordings

    try:
        res = import_recordings(recordings=recordings, config=config, overrides=overrides or [],
                                wrench_topic=wrench_topic, tf=tf, pose_topic=pose_topic,
                                reference_topic=reference_topic, joint_states_topic=joint_states_topic,
                                reaction=reaction, out=out, tare_s=tare_s,
                                echo=None if quiet else (lambda m: typer.echo(m, err=as_json)))
    except InputProblems as e:  # the config, a recording, the run directory
        _fail_config(e)
    typer.echo(res.result.to_json() if as_json else f"{res.result.table(False)}\nresults: {res.run_dir}")


@app.command(cls=_Command)
def export(
    run_dir: O.ExportRunArg,
    mcap: O.McapOut,
    trial: O.TrialOpt = 0,
    as_json: O.AsJson = False,
) -> None:
    """Write one trial of a simulated run as a ROS 2 MCAP (Foxglove, rviz2, PlotJuggler; docs/ros2.md).

    Example: sdlrun export results/hold_step/20261218T090000Z --mcap hold.mcap
    """
    from sdlrun.api import export_mcap

    try:
        res = export_mcap(run_dir=run_dir, mcap=mcap, trial=trial)
    except InputProblems as e:  # the run directory, the trial, the target file
        _fail_config(e)
    if res.note:
        typer.echo(f"note: {res.note}", err=True)
    if as_json:
        from sdlrun.metrics import METRIC

        json_out({"path": res.path, METRIC.trial.name: res.trial, "counts": res.counts, "note": res.note or None})
        return
    topics = ", ".join(f"{t} ({n})" for t, n in res.counts.items())
    typer.echo(f"wrote {res.path} (trial {res.trial}): {topics}")


if __name__ == "__main__":
    app()
