#!/usr/bin/env bash
# The PETSc backend against the engine on one machine (issue 30's numbers): a static solve, small
# kinematics, to 1e-6 of the load, by the engine on all cores, by PETSc on one process (all cores,
# then one thread: the single rank of a strong-scaling ratio) and on N ranks (the cores shared
# among them). Prints, a line a run: the solve's seconds
# (summary.json "solve_seconds"), the whole run's, the Krylov iterations, and the peak resident
# memory summed over the processes per particle.
#
# usage: tools/distributed_benchmark.sh [BODY...]   BODY: cube:N (N^3 particles on the cubic
#   lattice, l0 = 1 cm, one face held, a shear load on the opposite one), or a scene file
#   (scenes/plate_1m_particles.toml: the 10^6-particle plate). Default: cube:100 and the plate.
#   RANKS (default 2), MPSTOPO (default build/release/tools/mpstopo) from the environment.
set -euo pipefail
cd "$(dirname "$0")/.."
mpstopo=${MPSTOPO:-build/release/tools/mpstopo}
ranks=${RANKS:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
[ $# -gt 0 ] || set -- cube:100 scenes/plate_1m_particles.toml

cube_scene() {  # N -> a scene file
  local n=$1 side last
  side=$(python3 -c "print($n * 0.01)")
  last=$(python3 -c "print(($n - 1) * 0.01)")
  cat > "$work/cube$n.toml" <<TOML
name = "cube$n"
[material]
young_modulus = 100e9
poisson_ratio = 0.3
density = 5000
[lattice]
dimension = 3
spacing = 0.01
[domain]
boxes = [[0, 0, 0, $side, $side, $side]]
[[support]]
box = [0, 0, 0, 0.01, $side, $side]
[[load]]
box = [$last, 0, 0, $side, $side, $side]
force = [0, -1e6, 0]
[[probe]]
name = "far"
box = [$last, 0, 0, $side, $side, $side]
[solver]
kinematics = "small"
tolerance = 1e-6
TOML
  echo "$work/cube$n.toml"
}

# label, output folder, command...: runs it with each process's peak memory in $work/mem.*.
run() {
  local label=$1 out=$2; shift 2
  rm -f "$work"/mem.*
  local start end
  start=$(date +%s.%N)
  "$@" > /dev/null 2> "$work/err.txt" || { echo "$label: failed: $(tail -c 400 "$work/err.txt")"; return; }
  end=$(date +%s.%N)
  python3 - "$label" "$out/summary.json" "$work" "$start" "$end" <<'PY'
import glob, json, sys
label, summary, work, start, end = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5])
s = json.load(open(summary))
kb = sum(int(open(f).read().split()[0]) for f in glob.glob(work + "/mem.*"))
print(f"{label:34s} solve {s['solve_seconds']:7.2f} s  run {end - start:7.2f} s  "
      f"residual {s['residual']:.1e}  {kb * 1024 / s['particles']:6.0f} B/particle  "
      f"({s['particles']} particles, backend {s.get('backend')}, ranks {s.get('ranks')})")
PY
}

for body in "$@"; do
  case "$body" in
    cube:*) scene=$(cube_scene "${body#cube:}") ;;
    *) scene=$body ;;
  esac
  echo "== $body"
  run "engine, one process" "$work/e" /usr/bin/time -f "%M" -o "$work/mem.0" \
    "$mpstopo" simulate "$scene" -o "$work/e" --quiet
  run "petsc, one process" "$work/p1" /usr/bin/time -f "%M" -o "$work/mem.0" \
    "$mpstopo" simulate "$scene" -o "$work/p1" --quiet --backend petsc -- -ksp_converged_reason
  run "petsc, one process, one thread" "$work/p1t" /usr/bin/time -f "%M" -o "$work/mem.0" \
    "$mpstopo" simulate "$scene" -o "$work/p1t" --quiet --backend petsc --threads 1
  run "petsc, $ranks ranks" "$work/p$ranks" mpirun --oversubscribe -np "$ranks" \
    sh -c "exec /usr/bin/time -f %M -o $work/mem.\$OMPI_COMM_WORLD_RANK $mpstopo simulate $scene -o $work/p$ranks --quiet"
done
