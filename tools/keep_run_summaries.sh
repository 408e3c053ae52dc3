#!/bin/bash
# Copy what a results table needs from a sweep's run folders (ignored by git) into a kept folder:
# each finished run's config.yaml, eval.csv, point.json, summary.json, and the sweep's sweep.yaml; the sweep's
# summary.csv is merged into the kept one (tools/merge_summary_csv.py), so a worktree holding only new runs does not
# mark the runs kept before it "not run". A run still training (no summary.json yet) is left out, so a kept folder
# holds whole curves only.
#   bash tools/keep_run_summaries.sh runs/ladder/DoorKey-8x8 benchmarks/results/ladder/DoorKey-8x8
set -euo pipefail
src=$1; dst=$2
mkdir -p "$dst"
[ -f "$src/sweep.yaml" ] && cp "$src/sweep.yaml" "$dst/"
[ -f "$src/summary.csv" ] && "${PYTHON:-$(dirname "$0")/../.venv/bin/python}" "$(dirname "$0")/merge_summary_csv.py" "$src/summary.csv" "$dst/summary.csv"
for run in "$src"/*/; do
  [ -f "$run/eval.csv" ] || continue
  if [ ! -f "$run/summary.json" ]; then echo "left out (unfinished): $(basename "$run")"; continue; fi
  name=$(basename "$run"); mkdir -p "$dst/$name"
  for f in config.yaml eval.csv point.json summary.json; do [ -f "$run/$f" ] && cp "$run/$f" "$dst/$name/"; done
done
echo "kept $(ls "$dst"/*/summary.json 2>/dev/null | wc -l) finished runs in $dst"
