#!/usr/bin/env bash
# The README's error-against-resolution tables against docs/accuracy_sweep.csv, and that file
# against a fresh sweep of the coarser depths (tests/readme_figures.py).
# usage: readme_figures_test.sh ACCURACY_SWEEP_BINARY SOURCE_DIR WORK_DIR
set -eu
sweep=$1 source_dir=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
"$sweep" --depths 4,8 --csv "$work/sweep.csv" --plot "$work/sweep" > "$work/sweep.txt"
python3 "$(dirname "$0")/readme_figures.py" "$source_dir/README.md" "$source_dir/docs/accuracy_sweep.csv" "$work/sweep.csv"
