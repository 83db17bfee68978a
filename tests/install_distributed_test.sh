#!/usr/bin/env bash
# The distributed path as an outside project sees it: the build installed into a temporary
# prefix, examples/ configured against it with find_package(mpstopo), which must bring
# mpstopo::distributed and <mpstopo/mpstopo_distributed.h>; the example built from them alone and
# run on 2 MPI ranks gives the tip displacement of the engine's own run of the same scene to 1e-6
# relative (the scene's tolerance is 1e-6 of the load; measured 1e-9).
#
# usage: install_distributed_test.sh BUILD_DIR SOURCE_DIR MPIRUN WORK_DIR
set -uo pipefail
build=$1 source=$2 mpirun=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
. "$(dirname "$0")/test_helpers.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
prefix=$work/prefix
expect_status 0 "cmake --install $build" cmake --install "$build" --prefix "$prefix"
for f in include/mpstopo/mpstopo_distributed.h include/mpstopo/engine/distributed/distributed.h \
         include/mpstopo/engine/io/static_backend.h; do
  [ -e "$prefix/$f" ] || fail "the install has no $f"
done
expect_status 0 "configuring examples/ against the install" \
  cmake -S "$source/examples" -B "$work/examples" -G Ninja -DCMAKE_PREFIX_PATH="$prefix"
expect_status 0 "building distributed_cantilever against the install" \
  cmake --build "$work/examples" --target distributed_cantilever
example=$work/examples/distributed_cantilever
scene=$source/scenes/cantilever.toml
expect_status 0 "the engine's run" "$build/tools/mpstopo" simulate "$scene" -o "$work/engine" --quiet
expect_status 0 "distributed_cantilever on 2 ranks" \
  timeout 120 "$mpirun" --oversubscribe -np 2 "$example" "$scene" "$work/ranks"
cp "$work/out.txt" "$work/example_out.txt"
python3 - "$work/engine/summary.json" "$work/ranks/summary.json" "$work/example_out.txt" <<'PY' ||
import json, math, sys
engine, ranks = (json.load(open(f)) for f in sys.argv[1:3])
printed = open(sys.argv[3]).read()
want, got = engine["probes"]["tip"]["displacement"], ranks["probes"]["tip"]["displacement"]
rel = math.dist(want, got) / math.hypot(*want)
ok = ranks["backend"] == "petsc" and ranks["ranks"] == 2 and rel <= 1e-6 and "tip: " in printed
print(f"tip {got} against the engine's {want}: {rel:.1e} relative; backend {ranks['backend']}, ranks {ranks['ranks']}")
sys.exit(0 if ok else 1)
PY
  fail "the example on 2 ranks against the engine"
[ -e "$work/ranks/state.pvtu" ] || fail "the example on 2 ranks wrote no state.pvtu"
finish install_distributed
