#!/usr/bin/env bash
# Nothing lost, nothing hangs (issue 9): interrupted and killed runs, resumed runs that reach the
# design of an uninterrupted one bit for bit, files that are always whole, folders of older runs,
# checkpoints of other scenes, and bad input refused with its exit status and message.
# usage: robustness_test.sh MPSTOPO_BINARY SCENES_DIR WORK_DIR
set -u
bin=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "$0")/test_helpers.sh"
# The design and the history of two runs agree, but for the wall-clock column.
same_design() {  # dir_a, dir_b, description
  cmp -s "$1/final_particles.csv" "$2/final_particles.csv" || fail "$3: final designs differ"
  cmp -s <(cut -d, -f1-10,12 "$1/history.csv") <(cut -d, -f1-10,12 "$2/history.csv") ||
    fail "$3: histories differ"
}
# Every file a run left is whole: JSON parses, VTU and PVD end their XML, CSV rows are complete,
# PNG has its end chunk; no temporary file is left but by a killed process.
all_whole() {  # dir, description
  local f
  for f in "$1"/*; do
    case "$f" in
      *.json) python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$f" 2> /dev/null ||
                fail "$2: $f is not whole JSON" ;;
      *.vtu | *.pvd) [ "$(tail -c 11 "$f")" = "</VTKFile>" ] || fail "$2: $f is cut short" ;;
      *.csv) awk -F, 'NR == 1 { n = NF } NF != n { bad = 1 } END { exit bad }' "$f" ||
               fail "$2: $f has a cut row" ;;
      *.png) [ "$(tail -c 8 "$f" | head -c 4)" = "IEND" ] || fail "$2: $f is cut short" ;;
    esac
  done
}
# The 80 x 50 cantilever at spacing 0.5: 35 stages of some 50 ms, so that a signal sent after the
# third stage's checkpoint lands in the run (at spacing 1 a run takes 0.6 s).
scene=$work/cantilever_80x50_fine.toml
sed 's/^spacing = 1.0$/spacing = 0.5/' "$scenes/cantilever_80x50.toml" > "$scene"
grep -q '^spacing = 0.5$' "$scene" || fail "the scene's spacing was not set"
# Waits until the run `pid` writing into `dir` has finished `stages` stages (history.csv's rows).
wait_for_stages() {  # pid, dir, stages
  while kill -0 "$1" 2> /dev/null; do
    [ -s "$2/checkpoint.bin" ] && [ -s "$2/history.csv" ] && [ $(($(wc -l < "$2/history.csv") - 1)) -ge "$3" ] && return
    sleep 0.01
  done
}

# The uninterrupted reference.
expect_status 0 "reference run" "$bin" optimize "$scene" -o "$work/reference" --quiet
expect_in "$work/reference/summary.json" '"status": "finished"' "a finished run says so"
all_whole "$work/reference" "reference run"

# SIGINT and SIGTERM: the files of the last solved design, "interrupted", status 3; --resume
# then reaches the reference design.
# Job control on, so that the runs started with & keep SIGINT (a shell without it starts them
# with SIGINT ignored, and mpstopo leaves an ignored signal ignored).
set -m
for signal in INT TERM; do
  dir=$work/signal_$signal
  "$bin" optimize "$scene" -o "$dir" --quiet 2> "$work/err.txt" &
  pid=$!
  wait_for_stages $pid "$dir" 3
  kill -$signal $pid 2> /dev/null
  wait $pid
  status=$?
  # A run that ended before the signal tested nothing: a failure, not a note.
  [ $status -eq 3 ] || fail "SIG$signal: exit status $status, expected 3 (an interrupted run)"
  expect_in "$dir/summary.json" '"status": "interrupted"' "SIG$signal summary"
  expect_in "$dir/summary.json" '"stop_reason": "interrupted"' "SIG$signal stop reason"
  expect_in "$work/err.txt" "interrupted by SIG$signal" "SIG$signal message"
  all_whole "$dir" "SIG$signal"
  expect_status 0 "resume after SIG$signal" "$bin" optimize "$scene" -o "$dir" --resume --quiet
  same_design "$dir" "$work/reference" "resumed after SIG$signal"
done
set +m

# SIGKILL in the middle of a run, once its checkpoint of stage 2, 12 and 25 is written (wherever
# the next stage is then, its files half written or not): whatever is in the folder is whole,
# and --resume reaches the reference design.
for k in 2 12 25; do
  dir=$work/killed_$k
  "$bin" optimize "$scene" -o "$dir" --quiet 2> /dev/null &
  pid=$!
  wait_for_stages $pid "$dir" $k
  kill -KILL $pid 2> /dev/null
  wait $pid 2> /dev/null
  status=$?
  [ $status -eq 137 ] || fail "SIGKILL after stage $k: exit status $status, expected 137 (killed)"
  stage=$(($(wc -l < "$dir/history.csv") - 1))
  echo "killed after stage $k, at stage $stage"
  all_whole "$dir" "killed run $k"
  expect_status 0 "resume after SIGKILL $k" "$bin" optimize "$scene" -o "$dir" --resume --quiet
  same_design "$dir" "$work/reference" "resumed after SIGKILL $k"
done

# The same on the cubic lattice: a 3D design (38 stages of some 90 ms) killed once its checkpoint of
# stage 10 is written, then resumed, reaches the design of a run that never stopped, to the bit.
scene3d=$scenes/3d/design_cantilever.toml
expect_status 0 "3D reference run" "$bin" optimize "$scene3d" -o "$work/reference3d" --quiet
dir=$work/killed3d
"$bin" optimize "$scene3d" -o "$dir" --quiet 2> /dev/null &
pid=$!
wait_for_stages $pid "$dir" 10
kill -KILL $pid 2> /dev/null
wait $pid 2> /dev/null
status=$?
[ $status -eq 137 ] || fail "3D SIGKILL after stage 10: exit status $status, expected 137 (killed)"
all_whole "$dir" "killed 3D run"
expect_status 0 "resume of the 3D design" "$bin" optimize "$scene3d" -o "$dir" --resume --quiet
same_design "$dir" "$work/reference3d" "the 3D design resumed after SIGKILL"

# A checkpoint of another scene is refused, and the folder is left as it was.
sed 's/target_mass_ratio = 0.5/target_mass_ratio = 0.6/' "$scene" > "$work/other.toml"
cp "$work/reference/summary.json" "$work/summary_before.json"
expect_status 2 "resume with another scene" "$bin" optimize "$work/other.toml" -o "$work/reference" --resume
expect_in "$work/err.txt" "checkpoint.bin: a checkpoint of another scene" "another scene's checkpoint"
cmp -s "$work/summary_before.json" "$work/reference/summary.json" || fail "a refused resume changed the folder"
printf 'not a checkpoint' > "$work/fake.bin"
mkdir -p "$work/fake" && cp "$work/fake.bin" "$work/fake/checkpoint.bin"
expect_status 2 "resume from a damaged checkpoint" "$bin" optimize "$scene" -o "$work/fake" --resume
expect_in "$work/err.txt" "not an mpstopo checkpoint" "damaged checkpoint"
expect_status 2 "resume without a checkpoint" "$bin" optimize "$scene" -o "$work/empty_dir" --resume
expect_in "$work/err.txt" "no checkpoint to resume from" "no checkpoint"

# A folder used before: the old run's files go, a bad scene creates and touches nothing.
mkdir -p "$work/reused"
echo '{"valid": true}' > "$work/reused/summary.json"
echo 'old' > "$work/reused/stage_0999.vtu"
echo 'mine' > "$work/reused/notes.txt"
expect_status 0 "run into a used folder" "$bin" simulate "$scenes/cantilever.toml" -o "$work/reused" --quiet
[ -e "$work/reused/stage_0999.vtu" ] && fail "an old run's stage file survived a new run"
[ -e "$work/reused/notes.txt" ] || fail "a user's own file was removed"
expect_in "$work/reused/summary.json" '"status": "finished"' "the new summary replaced the old"
sed 's/poisson_ratio = 0.3/poisson_ratio = 0.7/' "$scenes/cantilever.toml" > "$work/bad.toml"
expect_status 2 "bad scene" "$bin" simulate "$work/bad.toml" -o "$work/never_made"
[ -e "$work/never_made" ] && fail "a bad scene created its output folder"

# Bad input: refused at once (status 2), with the problem named.
c=$scenes/cantilever.toml
refused() {  # description, expected text, scene file
  local start=$SECONDS
  expect_status 2 "$1" timeout 20 "$bin" simulate "$3" -o "$work/refused"
  expect_in "$work/err.txt" "$2" "$1"
  [ $((SECONDS - start)) -le 5 ] || fail "$1: took $((SECONDS - start)) s to refuse"
}
sed 's/poisson_ratio/poison_ratio/' "$c" > "$work/s1.toml"
refused "misspelt key" "poison_ratio: no such key here (did you mean poisson_ratio?)" "$work/s1.toml"
sed 's/^\[solver\]/[solvr]/' "$c" > "$work/s2.toml"
refused "misspelt table" "[solvr]: no such table here (did you mean [solver]?)" "$work/s2.toml"
sed 's/^\[\[support\]\]/[[supports]]/' "$c" > "$work/s3.toml"
refused "misspelt array of tables" "[[supports]]: no such table here (did you mean [[support]]?)" "$work/s3.toml"
sed 's/^spacing = 0.01 /spacing = 1e-5 /' "$c" > "$work/s4.toml"
refused "domain too large for the machine" "about 1.02e+09 particles, needing at least" "$work/s4.toml"
sed 's/^spacing = 0.01 /spacing = 1e-12 /' "$c" > "$work/s5.toml"
refused "cell index overflow" "a cell index does not fit a 32-bit integer" "$work/s5.toml"
sed 's/^boxes = .*/boxes = [[-0.02, 0.0, 1.0, 0.1], [1e7, 0.0, 1.00001e7, 0.1]]/' "$c" > "$work/s6.toml"
refused "domain far from the origin" "needing at least" "$work/s6.toml"
refused "/dev/zero as the scene" "larger than 16 MiB" /dev/zero
refused "a directory as the scene" "is a directory, not a scene file" "$scenes"
{ sed 's/^analysis = .*/analysis = "dynamic"/' "$c"; printf 'end_time = 0.001\noutput_interval = 0.01\n'; } > "$work/s7.toml"
refused "output interval above end_time" "output_interval = 0.01: expected an interval no longer than end_time = 0.001 s" "$work/s7.toml"
sed 's/^kinematics = .*/kinematics = "small"/' "$c" > "$work/s8.toml"
printf '[optimize]\ntarget_mass_ratio = 0.5\nfrozen = [[0.5, 0.0, 0.5, 0.1]]\n' >> "$work/s8.toml"
expect_status 2 "empty frozen box" "$bin" optimize "$work/s8.toml" -o "$work/refused"
expect_in "$work/err.txt" "[optimize] frozen = an array: expected a box [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax (not empty)" "empty frozen box"

# Warnings: accepted, and said.
{ cat "$c"; printf 'end_time = 1.0\n'; } > "$work/w1.toml"
expect_status 0 "end_time in a static analysis" "$bin" simulate "$work/w1.toml" -o "$work/w1"
expect_in "$work/err.txt" "warning: $work/w1.toml: [solver] end_time is read only by a dynamic analysis" "static end_time warning"
expect_in "$work/w1/summary.json" "end_time is read only by a dynamic analysis" "the summary keeps the warning"
awk '/^\[\[load\]\]/ { inload = 1 } inload && /^box/ { print "box = [-0.02, 0.0, 0.0, 0.1]"; inload = 0; next } { print }' "$c" > "$work/w2.toml"
expect_status 0 "a load the supports take" "$bin" simulate "$work/w2.toml" -o "$work/w2"
expect_in "$work/err.txt" "every particle it loads is fixed in its direction" "load on supports warning"

# A dynamic run whose end time is not a whole number of output intervals ends at it exactly.
{ sed 's/^analysis = .*/analysis = "dynamic"/' "$c"; printf 'end_time = 0.00105\noutput_interval = 0.0001\n'; } |
  sed 's/^kinematics = .*/kinematics = "small"/' > "$work/d1.toml"
expect_status 0 "dynamic run to end_time" "$bin" simulate "$work/d1.toml" -o "$work/d1" --quiet
expect_in "$work/d1/summary.json" '"end_time": 0.00105' "the run ends at end_time"
[ "$(tail -n 1 "$work/d1/probes.csv" | cut -d, -f1)" = "0.00105" ] || fail "the last sample is not at end_time"

# A picture title far wider than the picture is cut, not an error after the solve.
long=$(head -c 100000 /dev/zero | tr '\0' 'x')
sed "s/^name = .*/name = \"$long\"/" "$c" > "$work/title.toml"
expect_status 0 "a title longer than the picture" "$bin" simulate "$work/title.toml" -o "$work/title" --quiet

# Poisson's ratio 0.49999 (nearly incompressible) converges with the default solver settings.
sed 's/^poisson_ratio = 0.3/poisson_ratio = 0.49999/' "$c" > "$work/nu.toml"
grep -q "^poisson_ratio = 0.49999$" "$work/nu.toml" || fail "the scene of the incompressible case was not made"
start=$SECONDS
expect_status 0 "Poisson's ratio 0.49999" timeout 120 "$bin" simulate "$work/nu.toml" -o "$work/nu" --quiet
echo "Poisson's ratio 0.49999: $((SECONDS - start)) s"
# A static solve stopped by its wall-clock bound says so.
{ cat "$c"; printf 'max_seconds = 1e-9\n'; } > "$work/t.toml"
expect_status 1 "max_seconds reached" "$bin" simulate "$work/t.toml" -o "$work/t"
expect_in "$work/t/summary.json" "reached max_seconds" "the bound that stopped it is named"

finish robustness
