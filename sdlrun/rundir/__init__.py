"""Run directories and files on disk: layout, atomic writes, the manifest and its locks, control-log
formats (CSV, Parquet), and input paths confined to a directory.

May import: ``sdlrun.experiment.schema`` (the resolved config), ``sdlrun.control.log`` (the log's
columns), ``sdlrun.atomic``, ``sdlrun.errors``. Knows nothing of tasks, engines or reports.
"""
