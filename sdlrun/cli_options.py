"""The command line's arguments and options, each declared once as a type the commands annotate
with (Typer reads them). No logic: parsing is Typer's, everything else is :mod:`sdlrun.api`'s."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from sdlrun.choices import Executor

#: a flag's help shows no value placeholder
FLAG = ""


def _flag(name: str, text: str):
    return Annotated[bool, typer.Option(name, metavar=FLAG, help=text)]


def _path(name: str, metavar: str, text: str):
    return Annotated[Path | None, typer.Option(name, metavar=metavar, help=text)]


def complete_key(incomplete: str) -> list[str]:
    """Shell completion of ``--set``: the config paths (``controller.admittance.B_d=``) that start
    with what was typed, from the schema (sdlrun.experiment.docgen.config_keys)."""
    from sdlrun.experiment.docgen import config_keys  # lazy: only when the shell asks

    prefix = incomplete.lstrip("+~")
    sign = incomplete[: len(incomplete) - len(prefix)]
    return [f"{sign}{k}=" for k in config_keys() if k.startswith(prefix)][:200]


SetOpt = Annotated[list[str] | None, typer.Option(
    "--set", metavar="KEY=VALUE", autocompletion=complete_key,
    help="Override a config value, e.g. --set controller.admittance.B_d=40 (repeatable; a bare "
         "controller.admittance.B_d=40 argument is the same; +KEY=VALUE adds a key or appends to a list, "
         "~KEY deletes, as in Hydra).")]
VisionSetOpt = Annotated[list[str] | None, typer.Option(
    "--set", metavar="KEY=VALUE", autocompletion=complete_key,
    help="Override a config value, e.g. --set vision.detector=orb (repeatable; a bare vision.detector=orb argument "
         "is the same).")]
RunOut = _path("--out", "DIR", "Run directory (default results/<name>/<time>).")

# --- validate, schema -------------------------------------------------------------------------
ConfigsArg = Annotated[list[Path], typer.Argument(
    metavar="CONFIG_OR_DIR...", help="YAML files or directories (searched recursively).")]
PrintConfig = _flag("--print", "Print each composed, resolved config (YAML: defaults and overrides applied).")
SchemaOut = Annotated[Path | None, typer.Option("-o", "--out", metavar="FILE",
                                                help="Write the JSON Schema to this file.")]

# --- simulate ---------------------------------------------------------------------------------
SimConfigArg = Annotated[Path | None, typer.Argument(metavar="CONFIG",
                                                     help="Experiment YAML file (omit with --resume).")]
Trials = Annotated[int | None, typer.Option("--trials", min=1, metavar="N", help="Override trials.count.")]
Seed = Annotated[int | None, typer.Option("--seed", min=0, metavar="S", help="Override the run seed.")]
Gui = _flag("--gui", "Open the PyBullet GUI (needs a display).")
Quiet = _flag("--quiet", "Print only the summary and the run directory.")
Verbose = _flag("--verbose", "Also print one row per trial.")
AsJson = _flag("--json", "Print the summary as JSON on stdout (everything else on stderr).")
Workers = Annotated[int, typer.Option("--workers", min=1, metavar="N", help="Local worker processes.")]
ExecutorOpt = Annotated[Executor, typer.Option("--executor", metavar="local|ray",
                                               help="local (this process or a process pool) or ray.")]
Address = Annotated[str | None, typer.Option("--address", metavar="HOST:PORT",
                                             help="Ray cluster address (default: start a local one).")]
Resume = _path("--resume", "RUN_DIR", "Complete an interrupted run directory.")
Mlflow = Annotated[str | None, typer.Option(
    "--mlflow", metavar="URI", help="Log the run to MLflow at this tracking URI (e.g. sqlite:///mlruns.db).")]
Force = _flag("--force", "With --resume: resume even if config.resolved.yaml was edited since the start.")
Sweep = Annotated[list[str] | None, typer.Option(
    "--sweep", metavar="KEY=V1,V2",
    help="Sweep a config path, e.g. --sweep controller.admittance.B_d=20,50,80, or a range START:STOP:STEP "
         "(both ends included), e.g. --sweep controller.admittance.B_d=20:80:20 (repeatable: grid)")]

# --- evaluate-vision --------------------------------------------------------------------------
VisionConfigArg = Annotated[Path, typer.Argument(
    metavar="CONFIG", help="Experiment YAML file (its vision, camera, object sections).")]
Frames = Annotated[int | None, typer.Option("--frames", min=1, metavar="N", help="Override vision.frames.")]
Pairs = _path("--pairs", "DIR", "Directory with pairs.csv (template, scene, H[, points]): stages 1-3 on real image "
              "pairs.")
AllowAbsolute = _flag("--allow-absolute-paths",
                      "With --pairs or --recorded: let pairs.csv / frames.csv name files outside the directory.")
Recorded = _path("--recorded", "DIR|BAG", "Recorded RGB-D frames instead of rendered ones: a directory "
                 "(camera_info.yaml, frames.csv, colour, depth; docs/vision.md) or a ROS bag (docs/ros2.md).")
ColorTopic = Annotated[str, typer.Option("--color-topic", metavar="TOPIC", help="With --recorded BAG: colour images.")]
DepthTopic = Annotated[str, typer.Option("--depth-topic", metavar="TOPIC",
                                         help="With --recorded BAG: depth aligned to colour (16UC1 mm or 32FC1 m).")]
InfoTopic = Annotated[str, typer.Option("--camera-info-topic", metavar="TOPIC",
                                        help="With --recorded BAG: the colour camera's CameraInfo.")]
SaveFrames = _path("--save-frames", "DIR", "Also write the rendered frames in the --recorded format.")

# --- report -----------------------------------------------------------------------------------
RunDirsArg = Annotated[list[Path], typer.Argument(
    metavar="RUN_DIR...", help="Run directories of simulate and/or evaluate-vision.")]
ReportOut = _path("--out", "DIR", "Output directory (default RUN_DIR/report for one run, else results/report/<time>).")
Reference = _path("--reference", "FILE", "Paper figures YAML (default data/paper_reference.yaml).")

# --- import, export ---------------------------------------------------------------------------
RecordingsArg = Annotated[list[Path], typer.Argument(
    metavar="RECORDING...", help="ROS 2 bag (directory, .mcap, .db3), ROS 1 .bag or ur_rtde .csv; one trial each.")]
ImportConfig = Annotated[Path, typer.Option(
    "--config", metavar="CONFIG", help="A task: hold experiment YAML: the gains of the closed form and the metric "
    "settings.")]
WrenchTopic = Annotated[str, typer.Option("--wrench-topic", metavar="TOPIC",
                                          help="geometry_msgs/msg/WrenchStamped topic.")]
TfPair = Annotated[str, typer.Option("--tf", metavar="PARENT:CHILD",
                                     help="Base and tool frames in /tf (the tool's origin is the position x).")]
PoseTopic = Annotated[str | None, typer.Option(
    "--pose-topic", metavar="TOPIC", help="Tool pose topic (PoseStamped/PointStamped) instead of /tf.")]
ReferenceTopic = Annotated[str | None, typer.Option(
    "--reference-topic", metavar="TOPIC", help="Nominal pose x_d (default: the tool's mean pose before the push).")]
JointStatesTopic = Annotated[str | None, typer.Option(
    "--joint-states-topic", metavar="TOPIC", help="sensor_msgs/msg/JointState topic (default /joint_states if "
    "present).")]
TareS = Annotated[float, typer.Option("--tare-s", min=0.0, max=60.0, metavar="S",
                                      help="The mean force over the first S seconds is taken as zero (0: no tare).")]
Reaction = _flag("--reaction", "The sensor reports the reaction (-F_ext): flip the wrench's sign.")
ExportRunArg = Annotated[Path, typer.Argument(metavar="RUN_DIR", help="A simulate run directory.")]
McapOut = Annotated[Path, typer.Option("--mcap", metavar="FILE", help="The ROS 2 MCAP file to write.")]
TrialOpt = Annotated[int, typer.Option("--trial", min=0, metavar="N", help="Which trial to export.")]
