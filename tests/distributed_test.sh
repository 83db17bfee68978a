#!/usr/bin/env bash
# The PETSc backend across MPI ranks (issue 30): `mpirun -np N mpstopo simulate` on 1, 2 and 3
# ranks gives the single-process engine's equilibrium to the solver's tolerance (the probe's
# displacement within 1e-6 relative, every particle's within 1e-5 of the largest; the scenes ask
# for 1e-8 or 1e-6 of the load, and the two solvers' different iterations then differ by 1e-7 at
# most, measured), with the cells in the engine's order whatever the ranks; on lattices cut so
# that a rank owns a sliver of two cells, a rank owns no particle, and supports and loads lie on
# the boundary between ranks; the state as state.pvtu with one piece a rank, which VTK's reader
# joins into the engine's grid; summary.json's "backend" and "ranks"; a bad scene or a dynamic one
# refused on every rank with one message and exit status 2 (also when one rank alone refuses it),
# and a failure of one rank ending all of them with exit status 3.
#
# usage: distributed_test.sh MPSTOPO MPIRUN SOURCE_DIR WORK_DIR
set -uo pipefail
mpstopo=$1 mpirun=$2 source=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
. "$(dirname "$0")/test_helpers.sh"
# CI runs as root, and has fewer cores than ranks. In a container without ptrace rights Open MPI's
# single-copy transfers between ranks fail (open-mpi/ompi#4948): the copy through shared memory
# works everywhere, and the messages here are small.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
compare="$(dirname "$0")/compare_runs.py"
# The parallel .vtu opened by VTK's reader (Debian's python3-vtk9, tools/setup.sh).
vtk_python=/usr/bin/python3
if ! "$vtk_python" -c "import vtkmodules.vtkIOXML" 2> /dev/null; then
  [ "${MPSTOPO_NO_SKIP:-0}" = 1 ] && fail "no vtk module for $vtk_python, and MPSTOPO_NO_SKIP=1"
  echo "note: $vtk_python has no vtk module: the .pvtu files are not read back"
  vtk_python=
fi
# Every run here takes seconds: one that has not ended in two minutes hangs, and fails.
ranks() {  # N, then the mpstopo arguments
  local n=$1; shift
  timeout 120 "$mpirun" --oversubscribe -np "$n" "$mpstopo" "$@"
}

# name scene rank-counts [PETSc options]: the engine's run, then PETSc's on each rank count.
# probe_limit: the probe's relative tolerance ("-": none, a probe at rest by symmetry).
probe_limit=1e-6
agree() {
  local name=$1 scene=$2 counts=$3; shift 3
  expect_status 0 "$name: the engine" "$mpstopo" simulate "$scene" -o "$work/$name.engine" --quiet
  for n in $counts; do
    local out="$work/$name.$n"
    if [ "$n" = 1 ]; then
      expect_status 0 "$name on 1 process" timeout 120 "$mpstopo" simulate "$scene" -o "$out" --quiet --backend petsc -- "$@"
    else
      expect_status 0 "$name on $n ranks" ranks "$n" simulate "$scene" -o "$out" --quiet -- "$@"
    fi
    python3 "$compare" "$work/$name.engine" "$out" "$probe_limit" || fail "$name on $n ranks differs from the engine"
    if [ "$n" != 1 ] && [ -n "$vtk_python" ]; then
      "$vtk_python" "$(dirname "$0")/check_pvtu.py" "$work/$name.engine" "$out" "$n" > "$work/pvtu.txt" 2>&1 ||
        fail "$name on $n ranks: state.pvtu: $(grep -v '^ok' "$work/pvtu.txt")"
      [ ! -e "$out/state.vtu" ] || fail "$name on $n ranks: a state.vtu beside state.pvtu"
    fi
    python3 - "$out/summary.json" "$n" <<'PY' || fail "$name on $n ranks: summary.json's backend or ranks"
import json, sys
s = json.load(open(sys.argv[1]))
sys.exit(0 if s["backend"] == "petsc" and s["ranks"] == int(sys.argv[2]) else 1)
PY
  done
}

agree cantilever_finite "$source/scenes/cantilever.toml" "1 2 3"
agree cantilever_3d "$source/scenes/3d/cantilever.toml" "1 2 3"
probe_limit=- agree torsion_bar "$source/scenes/3d/torsion_bar.toml" "2 3"
agree elastica_3 "$source/scenes/validation/elastica_3_n8.toml" "2"
agree finite_cantilever_3d "$source/tests/data/distributed/finite_cantilever_3d.toml" "2 3"
agree linear_cantilever "$source/scenes/validation/linear_cantilever_n8.toml" "2"
agree sliver "$source/tests/data/distributed/sliver_column.toml" "3" -da_processors_x 3 -da_processors_y 1
agree empty_quarter "$source/tests/data/distributed/empty_quarter.toml" "4" -da_processors_x 2 -da_processors_y 2
agree split_beam "$source/tests/data/distributed/split_beam.toml" "2" -da_processors_x 2 -da_processors_y 1
agree split_beam_4 "$source/tests/data/distributed/split_beam.toml" "4" -da_processors_x 4 -da_processors_y 1

# The engine's own files and order from rank 0 alone: one summary, one progress line a run.
ranks 2 simulate "$source/scenes/cantilever.toml" -o "$work/lines" > "$work/out.txt" 2> "$work/err.txt"
[ "$(grep -c 'particles, .* bonds' "$work/err.txt")" = 1 ] ||
  fail "the run's first line is not printed once: $(head -c 400 "$work/err.txt")"

# A bad scene: every rank refuses it, one message, exit status 2, no folder.
printf 'name = "bad"\n[material]\nyoung_modulus = -1\n' > "$work/bad.toml"
expect_status 2 "a bad scene on 2 ranks" ranks 2 simulate "$work/bad.toml" -o "$work/bad_out"
[ "$(grep -c 'error' "$work/err.txt")" = 1 ] || fail "the bad scene's message is not printed once: $(cat "$work/err.txt")"
[ ! -e "$work/bad_out" ] || fail "a bad scene left a folder"
# A scene refused by one rank alone (here rank 1 is given the bad scene, as a file that only one
# node cannot read would do): every rank stops with exit status 2 and that rank's message, once,
# and no folder; before the ranks agreed on the scene, rank 0 waited for rank 1 for ever.
expect_status 2 "a scene refused by rank 1 alone" timeout 120 "$mpirun" --oversubscribe \
  -np 1 "$mpstopo" simulate "$source/scenes/cantilever.toml" -o "$work/one_bad" : \
  -np 1 "$mpstopo" simulate "$work/bad.toml" -o "$work/one_bad"
[ "$(grep -c 'error' "$work/err.txt")" = 1 ] || fail "rank 1's message is not printed once: $(cat "$work/err.txt")"
expect_in "$work/err.txt" "young_modulus = -1" "rank 1's message"
[ ! -e "$work/one_bad" ] || fail "a scene refused by one rank left a folder"
# A dynamic analysis is the engine's alone.
expect_status 2 "a dynamic scene on 2 ranks" ranks 2 simulate "$source/scenes/cantilever_dynamic.toml" -o "$work/dyn"
expect_in "$work/err.txt" "static analyses only" "the dynamic scene's message"
# Finite kinematics in single precision is refused, with a reason: the tangent's differences of
# float forces keep too few digits.
sed 's/^kinematics = "finite"$/kinematics = "finite"\nprecision = "float"/' \
  "$source/tests/data/distributed/finite_cantilever_3d.toml" > "$work/float_finite.toml"
expect_status 1 "finite kinematics in float on 2 ranks" ranks 2 simulate "$work/float_finite.toml" \
  -o "$work/float_finite"
expect_in "$work/float_finite/summary.json" "double precision only" "the float finite scene's failure"
# A failure on one rank alone (rank 0 cannot create the folder) ends every rank: exit status 3,
# the message from that rank, no hang.
touch "$work/a_file"
expect_status 3 "a folder rank 0 cannot create" timeout 120 "$mpirun" --oversubscribe -np 2 "$mpstopo" simulate \
  "$source/scenes/cantilever.toml" -o "$work/a_file/out"
expect_in "$work/err.txt" "cannot create the output directory" "the failing rank's message"
# optimize runs on one process.
expect_status 2 "optimize under mpirun" ranks 2 optimize "$source/scenes/cantilever.toml" -o "$work/opt"
expect_in "$work/err.txt" "runs on one process" "optimize's message under mpirun"
# --backend engine with PETSc options is a usage error.
expect_status 2 "PETSc options for the engine" "$mpstopo" simulate "$source/scenes/cantilever.toml" -o "$work/x" \
  --backend engine -- -ksp_monitor

finish distributed
