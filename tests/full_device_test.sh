#!/usr/bin/env bash
# Every write failure is an error (issue 9): runs into a file system too small for their files,
# at every size from one page up to what the run needs, each end with exit status 3 and a message
# that names the file and "No space left on device", or succeed whole. Never status 0 with a file
# missing or cut, never a torn file. Each kind of output file must have been the one that failed
# at some size. Needs a tmpfs mount: as root, or in a user namespace (unshare -rm); else skipped
# (status 77).
# usage: full_device_test.sh MPSTOPO_BINARY WORK_DIR
set -u
bin=$1 work=$2
if [ "${3:-}" != "--inside" ]; then
  rm -rf "$work" && mkdir -p "$work"
  if [ "$(id -u)" -eq 0 ]; then exec "$0" "$bin" "$work" --inside; fi
  if unshare -rm true 2> /dev/null; then exec unshare -rm "$0" "$bin" "$work" --inside; fi
  # CI has root: there a skip would hide the test, so it is a failure (MPSTOPO_NO_SKIP, .ci/run).
  if [ "${MPSTOPO_NO_SKIP:-0}" = 1 ]; then echo "FAIL: no tmpfs mount here, and MPSTOPO_NO_SKIP=1"; exit 1; fi
  echo "SKIP: no tmpfs mount here (not root, no user namespaces)"
  exit 77
fi
source "$(dirname "$0")/test_helpers.sh"
scene=$(cd "$(dirname "$0")" && pwd)/data/small_optimize.toml
mnt=$work/mnt
mkdir -p "$mnt"
# What each command writes, on a disk with room.
run() {  # command, dir
  if [ "$1" = optimize ]; then
    "$bin" optimize "$scene" -o "$2" --pictures-every 10 --quiet  # 5 stage files: fewer sizes to try
  else
    "$bin" simulate "$scene" -o "$2" --quiet
  fi
}
declare -A failed_file
for command in optimize simulate; do
  run $command "$work/roomy_$command" 2> /dev/null || fail "$command: the run with room failed"
  need_kb=$(du -sk "$work/roomy_$command" | cut -f1)
  tried=0
  for ((kb = 4; kb <= need_kb + 64; kb += 4)); do
    mount -t tmpfs -o size=${kb}k tmpfs "$mnt" || { fail "cannot mount a tmpfs"; break 2; }
    run $command "$mnt/out" 2> "$work/err.txt"
    status=$?
    tried=$((tried + 1))
    if [ $status -eq 0 ]; then
      for f in "$work/roomy_$command"/*; do
        name=$(basename "$f")
        [ -e "$mnt/out/$name" ] || fail "$command at $kb KiB: status 0 without $name"
      done
      grep -q '"status": "finished"' "$mnt/out/summary.json" || fail "$command at $kb KiB: status 0, summary not finished"
    elif [ $status -eq 3 ]; then
      grep -q "No space left on device" "$work/err.txt" || fail "$command at $kb KiB: $(cat "$work/err.txt")"
      file=$(sed -n "s|^mpstopo: error: $mnt/out/\([^:]*\): .*|\1|p" "$work/err.txt")
      [ -n "$file" ] || fail "$command at $kb KiB: the message names no output file: $(cat "$work/err.txt")"
      kind=$(echo "$file" | sed 's/[0-9]\{4\}/NNNN/')
      failed_file[$kind]=1
    else
      fail "$command at $kb KiB: exit status $status: $(head -c 300 "$work/err.txt")"
    fi
    # Whatever is there is whole: the summary, if written, parses.
    if [ -s "$mnt/out/summary.json" ]; then
      python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$mnt/out/summary.json" 2> /dev/null ||
        fail "$command at $kb KiB: summary.json is torn"
    fi
    umount "$mnt"
  done
  echo "$command: $tried sizes from 4 KiB to $((need_kb + 64)) KiB"
done
echo "files that failed at some size: ${!failed_file[*]}"
for kind in summary.json history.csv checkpoint.bin stages.pvd stage_NNNN.vtu topology_stage_NNNN.png \
  final_particles.csv topology.png relative_std.png particles.csv state.vtu von_mises.png final.vtu \
  deformed.png evolution.png design.svg design.dxf design.stl; do
  [ -n "${failed_file[$kind]:-}" ] || fail "no size made $kind the file that failed"
done
finish full-device
