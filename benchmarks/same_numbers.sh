#!/usr/bin/env bash
# Runs the structure issue's acceptance set (paper_sim, hold_step, contact, bench_hard --trials 20, in
# both engines) into OUT and writes the md5 sums of every metrics.csv and summary.csv to OUT/sums.txt.
# Compare two trees' numbers with `diff A/sums.txt B/sums.txt` (empty: byte-identical).
#   benchmarks/same_numbers.sh OUT [TREE]   # TREE: another checkout to run (default: this one)
# Serial, workers and Ray give the same bytes (docs/campaigns.md), so bench_hard runs on 2 workers.
set -u
out=$(realpath -m "$1"); tree=$(realpath "${2:-$(dirname "$0")/..}")
py="$(cd "$(dirname "$0")/.." && pwd)/.venv/bin/python"  # the venv's own (a resolved symlink is the bare Python)
mkdir -p "$out"; cd "$tree"
run() { PYTHONPATH="$tree" "$py" -m sdlrun.cli simulate "$@" --quiet > /dev/null 2>&1 || echo "failed: $*" >&2; }
for eng in pybullet mujoco; do
  run configs/paper_sim.yaml --set sim.engine=$eng --out "$out/paper_sim_$eng"
  run configs/hold_step.yaml --set sim.engine=$eng --out "$out/hold_step_$eng"
  run configs/contact.yaml --set sim.engine=$eng --out "$out/contact_$eng"
  run configs/bench_hard.yaml --trials 20 --workers 2 --set sim.engine=$eng --out "$out/bench_hard_$eng"
done
cd "$out" && md5sum */metrics.csv */summary.csv | sort -k2 > sums.txt && cat sums.txt
