#!/usr/bin/env bash
# A deterministic run of the scene reader's fuzz target: a fixed seed and a fixed number of inputs
# (FUZZ_RUNS, default 150000), starting from the corpus of valid and broken scenes in the
# repository. New inputs go to a work folder, never into the repository. Fails on any crash,
# uncaught exception, sanitizer report, leak, input slower than 10 s or allocation above 2 GiB.
# usage: run_fuzz.sh FUZZ_BINARY CORPUS_DIR WORK_DIR
set -u
bin=$1 corpus=$2 work=$3
runs=${FUZZ_RUNS:-150000}
rm -rf "$work" && mkdir -p "$work/new"
cd "$work" || exit 1
"$bin" -seed=1 -runs="$runs" -max_len=8192 -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
  -detect_leaks=1 -print_final_stats=1 "$work/new" "$corpus" > "$work/log.txt" 2>&1
status=$?
grep -E "^Done|stat::number_of_executed_units|stat::new_units_added|stat::peak_rss_mb" "$work/log.txt"
if [ $status -ne 0 ]; then
  tail -n 60 "$work/log.txt"
  echo "the fuzzer found a defect (exit status $status); the input is in $work"
  exit 1
fi
echo "fuzz_scene: $runs inputs from seed 1, no crash, hang or leak"
