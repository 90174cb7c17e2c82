"""One module per task: how a single trial of that task runs and what it records (the registry in
:mod:`.registry` maps a config's ``task`` to its trial function).

May import every layer below (``core``, ``robot``, ``sim``, ``control``, ``planning``, ``vision``,
``experiment``, ``metrics``, ``rundir``, ``figures``); never ``campaign``, ``reporting`` or the CLI.
"""
