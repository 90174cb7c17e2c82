"""The run's sections: ``trials`` (count and per-trial draws), ``sweep`` and ``output``.
"""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from sdlrun.choices import (
    PlotsMode,
    SweepMode,
    TimeseriesFormat,
)
from sdlrun.experiment.sections.base import LocatedError, NonNegFloat, Vec3, _Model


class TrialsConfig(_Model):
    """How many trials, and how each one randomises the scene (uniform, seeded)."""

    count: int = Field(1, ge=1, le=100_000, description="trials in the run (each seeded from the run seed and its id)")
    object_position_range_m: Vec3 = Field((0.0, 0.0, 0.0), description="± range per base axis")
    object_yaw_range_deg: NonNegFloat = Field(0.0, description="± range of the holder's yaw about the vertical (deg)")
    camera_noise_scale: NonNegFloat = Field(1.0, description="multiplies camera noise std devs")
    light_ambient_range: tuple[NonNegFloat, NonNegFloat] | None = Field(
        None, description="task: grasp: ambient light coefficient drawn per trial (null: the renderer's default "
        "light)")
    light_diffuse_range: tuple[NonNegFloat, NonNegFloat] = Field((0.2, 0.5), description="with light_ambient_range: "
                                                                 "diffuse coefficient drawn per trial")
    docking_error_m: tuple[NonNegFloat, NonNegFloat] = Field(
        (0.0, 0.0), description="task: grasp: the mobile base's docking error, ± x, y (base frame), drawn per trial: "
        "the bench (holder, shelf, distractors) moves by it relative to the robot; vision must absorb it")
    docking_error_deg: NonNegFloat = Field(0.0, le=45.0, description="± yaw of the docking error about the base's "
                                           "vertical axis (deg)")

    @model_validator(mode="after")
    def _ranges(self) -> TrialsConfig:
        for name in ("light_ambient_range", "light_diffuse_range"):
            r = getattr(self, name)
            if r is not None and r[0] > r[1]:
                raise LocatedError((name,), f"low {r[0]} exceeds high {r[1]}")
        return self


class SweepConfig(_Model):
    """A parameter study: every point is a sub-run (``points/pNNN``) with its own resolved config."""

    mode: SweepMode = Field(SweepMode.GRID, description="grid: every combination; zip: i-th values together")
    parameters: dict[str, list[float | int | bool | str | list[float]]] = Field(
        ..., min_length=1, description="config path -> values, e.g. controller.admittance.B_d: [20, 50, 80]")

    @model_validator(mode="after")
    def _shapes(self) -> SweepConfig:
        for k, v in self.parameters.items():
            if not v:
                raise LocatedError(("parameters", k), "needs at least one value")
        if self.mode is SweepMode.ZIP and len({len(v) for v in self.parameters.values()}) > 1:
            raise LocatedError(("parameters",), "zip needs the same number of values for every parameter")
        return self


class OutputConfig(_Model):
    """Where results go."""

    dir: str | None = Field(None, description="default results/<name>/<timestamp>")
    plots: PlotsMode = Field(PlotsMode.FIRST, description="per-trial figures: all trials, the first (trial 0), or none "
                             "(true/false mean all/none)")
    timeseries_format: TimeseriesFormat = Field(TimeseriesFormat.CSV, description="per-trial control log: csv, or "
                                                "parquet (pip install 'sdlrun[parquet]'; float32 but the clock)")
    mlflow_uri: str | None = Field(None, max_length=4096, description="log the run to MLflow at this tracking URI "
                                   "(e.g. sqlite:///mlruns.db; pip install 'sdlrun[mlflow]'); --mlflow overrides")
    camera_frames: bool = Field(False, description="grasp: keep every look's RGB-D frame in trials/NNNN/camera (the "
                                "recorded-frames format, ~1.7 MB a look; sdlrun export writes them as images)")

    @field_validator("plots", mode="before")
    @classmethod
    def _plots_bool(cls, v):
        return {True: PlotsMode.ALL, False: PlotsMode.NONE}.get(v, v) if isinstance(v, bool) else v


