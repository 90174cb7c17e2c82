"""One module per task: how a single trial of that task runs and what it records."""
