#!/usr/bin/env bash
# The paper's Case 2: optimise the beam at the design loads of Case 2.1 (10 MN/m^2) and 2.3
# (200 MN/m^2), then analyse each design under both loads with finite kinematics, by the
# particle engine and by CalculiX (NLGEOM, one element per particle: 8-node plane elements, or
# 20-node bricks for the 3D pair scenes/3d/case2_1.toml and case2_3.toml), and print the 2 x 2
# table of the load-point displacement (the mean vertical displacement of the loaded patch). Each
# design should perform best (deflect least) under its own load.
#
# usage: tools/case2_cross_evaluation.sh [BUILD_DIR] [OUT_DIR] [SCENES]
#   SCENES: the folder of case2_1.toml and case2_3.toml, scenes (the default) or scenes/3d
set -euo pipefail
build=${1:-build/release}
out=${2:-out/case2}
scenes=${3:-scenes}
mkdir -p "$out"
for c in 1 3; do
  [ -s "$out/case2_$c/final_particles.csv" ] ||
    "$build/tools/mpstopo" optimize "$scenes/case2_$c.toml" -o "$out/case2_$c" --quiet --pictures-every 0
done
printf '%-10s %-12s %16s %16s\n' design load engine_uy_m calculix_uy_m
for design in 1 3; do
  for load in 1 3; do
    json=$("$build/tools/evaluate_design" "$scenes/case2_$load.toml" "$out/case2_$design/final_particles.csv" --calculix \
             --work "$out/calculix_${design}_$load")
    echo "$json" > "$out/evaluate_design${design}_load${load}.json"
    python3 - "$design" "$load" <<PY
import json, sys
d = json.loads('''$json''')
print('%-10s %-12s %16.6g %16.6g' % ('case2_' + sys.argv[1], 'case2_' + sys.argv[2], d['probes']['load'][1], d['calculix']['probes']['load'][1]))
PY
  done
done
