#!/usr/bin/env bash
# The command-line contract of `mpstopo`: files, exit status, messages, usage and version, and
# results that do not depend on the number of threads.
# usage: cli_test.sh MPSTOPO_BINARY SCENES_DIR WORK_DIR [--sanitized]
# --sanitized (the sanitizer build): without the README's first command, a whole design of the
# paper's Case 1, whose code the small designs here run too; the release build runs it.
set -u
bin=$1 scenes=$2 work=$3 sanitized=${4:-}
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "$0")/test_helpers.sh"

# A static run writes its files and exits 0.
expect_status 0 "static cantilever" "$bin" simulate "$scenes/cantilever.toml" -o "$work/static"
for f in summary.json particles.csv state.vtu; do [ -s "$work/static/$f" ] || fail "static: $f missing"; done
expect_in "$work/static/particles.csv" "i,j,x0,y0,ux,uy,rotation,von_mises,hydrostatic" "particles.csv header"
expect_in "$work/static/summary.json" '"converged": true' "summary converged"
expect_in "$work/static/state.vtu" '<VTKFile type="UnstructuredGrid"' "vtu"

# The same with one and two threads: identical files.
expect_status 0 "one thread" "$bin" simulate "$scenes/cantilever.toml" -o "$work/t1" --threads 1 --quiet
expect_status 0 "two threads" "$bin" simulate "$scenes/cantilever.toml" -o "$work/t2" --threads 2 --quiet
cmp -s "$work/t1/particles.csv" "$work/t2/particles.csv" || fail "particles.csv differs between 1 and 2 threads"

# A dynamic run writes the probe history (a short stretch of the example scene).
sed 's/^end_time = .*/end_time = 0.002/' "$scenes/cantilever_dynamic.toml" > "$work/dynamic.toml"
expect_status 0 "dynamic cantilever" "$bin" simulate "$work/dynamic.toml" -o "$work/dynamic" --quiet
expect_in "$work/dynamic/probes.csv" "time,tip_ux,tip_uy" "probes.csv header"
expect_in "$work/dynamic/summary.json" '"finished": true' "dynamic summary"

# Not converged: exit 1, and the summary says so.
sed 's/^tolerance = .*/tolerance = 1e-12\nmax_iterations = 1/' "$scenes/cantilever.toml" > "$work/unconverged.toml"
expect_status 1 "non-convergence" "$bin" simulate "$work/unconverged.toml" -o "$work/unconverged"
expect_in "$work/unconverged/summary.json" '"converged": false' "non-converged summary"
expect_in "$work/err.txt" "did NOT converge" "non-convergence message"

# Bad input: exit 2 with a message naming file, key and expectation.
sed 's/^poisson_ratio = .*/poisson_ratio = 0.7/' "$scenes/cantilever.toml" > "$work/bad.toml"
expect_status 2 "bad poisson ratio" "$bin" simulate "$work/bad.toml" -o "$work/bad"
expect_in "$work/err.txt" "bad.toml:" "bad input names the file"
expect_in "$work/err.txt" "[material] poisson_ratio = 0.7: expected a number in (-1, 0.5)" "bad input names key and range"
expect_status 2 "missing scene" "$bin" simulate "$work/nowhere.toml" -o "$work/x"
expect_in "$work/err.txt" "no such scene file" "missing scene message"
expect_status 2 "unknown option" "$bin" simulate "$scenes/cantilever.toml" -o "$work/x" --fast
expect_in "$work/err.txt" "unknown option --fast" "unknown option message"
expect_status 2 "no command" "$bin"

# A bad MPSTOPO_SIMD is the user's input: exit 2, naming the variable, its value and the choices.
MPSTOPO_SIMD=bogus expect_status 2 "bad MPSTOPO_SIMD" "$bin" simulate "$scenes/cantilever.toml" -o "$work/simd" --quiet
expect_in "$work/err.txt" "MPSTOPO_SIMD=bogus: expected an instruction set this build has" "bad MPSTOPO_SIMD message"

# The version, each command's own usage, and an unknown command named before anything else.
expect_status 0 "version" "$bin" --version
grep -Eq '^mpstopo [0-9]+\.[0-9]+\.[0-9]+$' "$work/out.txt" || fail "--version printed '$(cat "$work/out.txt")'"
version=$(cut -d' ' -f2 "$work/out.txt")
expect_in "$work/static/summary.json" "\"version\": \"$version\"" "summary names the version"
expect_status 0 "simulate --help" "$bin" simulate --help
expect_in "$work/out.txt" "usage: mpstopo simulate" "simulate usage"
grep -q "pictures-every" "$work/out.txt" && fail "simulate --help lists an optimize option"
expect_status 0 "optimize --help" "$bin" optimize --help
expect_in "$work/out.txt" "usage: mpstopo optimize" "optimize usage"
expect_in "$work/out.txt" "--pictures-every" "optimize usage lists its option"
expect_status 2 "unknown command" "$bin" simulat "$scenes/cantilever.toml"
expect_in "$work/err.txt" "unknown command 'simulat'" "unknown command message"
grep -q "no output directory" "$work/err.txt" && fail "an unknown command was not reported first"
expect_status 2 "optimize option for simulate" "$bin" simulate "$scenes/cantilever.toml" -o "$work/x" --pictures-every 2
expect_in "$work/err.txt" "unknown option --pictures-every for simulate" "simulate rejects --pictures-every"

# optimize: the files of the issue, a valid design, progress lines unless --quiet.
expect_status 0 "optimize" "$bin" optimize "$(dirname "$0")/data/small_optimize.toml" -o "$work/opt" --pictures-every 5
for f in history.csv summary.json final_particles.csv topology.png relative_std.png topology_stage_0000.png stage_0000.vtu stages.pvd; do
  [ -s "$work/opt/$f" ] || fail "optimize: $f missing"
done
expect_in "$work/opt/history.csv" "stage,mass_ratio,mean_von_mises,std_von_mises,relative_std,removed,born,ca_radius,solve_iterations,residual,wall_seconds" "history header"
for key in '"stages"' '"mass_ratio"' '"relative_std_initial"' '"relative_std_final"' '"stop_reason"' '"converged": true' '"wall_seconds"' '"particles"'; do
  expect_in "$work/opt/summary.json" "$key" "optimize summary"
done
expect_in "$work/err.txt" "stage    0  mass ratio 1.0000" "optimize progress"
expect_status 0 "optimize quietly" "$bin" optimize "$(dirname "$0")/data/small_optimize.toml" -o "$work/opt_quiet" --quiet --pictures-every 0
[ -s "$work/err.txt" ] && fail "optimize --quiet printed: $(head -c 200 "$work/err.txt")"
cmp -s "$work/opt/final_particles.csv" "$work/opt_quiet/final_particles.csv" || fail "the design depends on the output options"
# The README's first command, the paper's Case 1: exit 0, a valid design at the target, and every
# file the README lists for it.
if [ "$sanitized" != --sanitized ]; then
  expect_status 0 "README's first command" "$bin" optimize "$scenes/case1_cantilever.toml" -o "$work/case1" --quiet
  for f in topology.png deformed.png relative_std.png topology_stage_0000.png topology_stage_0040.png evolution.png \
           final.vtu design.dxf design.svg design.stl history.csv summary.json final_particles.csv checkpoint.bin; do
    [ -s "$work/case1/$f" ] || fail "case 1: $f missing"
  done
  expect_in "$work/case1/summary.json" '"valid": true' "case 1 is valid"
  expect_in "$work/case1/summary.json" '"stop_reason": "settled"' "case 1 settles"
  grep -Eq '"mass_ratio": 0\.(39|40)' "$work/case1/summary.json" || fail "case 1: mass ratio not at the target 0.4"
fi
# A design that does not reach the target (stopped by max_stages): exit 1, valid false.
sed 's/^target_mass_ratio = 0.5$/target_mass_ratio = 0.5\nmax_stages = 3/' "$(dirname "$0")/data/small_optimize.toml" > "$work/three_stages.toml"
expect_status 1 "optimize short of the target" "$bin" optimize "$work/three_stages.toml" -o "$work/three" --quiet
expect_in "$work/three/summary.json" '"valid": false' "short of the target: not valid"
expect_in "$work/three/summary.json" '"stop_reason": "max_stages"' "short of the target: max_stages"
# Load cases: a compliance column a case, each case's compliance in the summary, and no --resume.
expect_status 0 "two load cases" "$bin" optimize "$(dirname "$0")/data/small_two_cases.toml" -o "$work/cases" --quiet --pictures-every 0
head -1 "$work/cases/history.csv" | grep -q ',compliance,compliance_top,compliance_bottom$' ||
  fail "two load cases: history header $(head -1 "$work/cases/history.csv")"
python3 -c 'import json, sys; c = json.load(open(sys.argv[1]))["case_compliance"]; sys.exit(not (set(c) == {"top", "bottom"} and all(v > 0 for v in c.values())))' \
  "$work/cases/summary.json" || fail "two load cases: case_compliance"
expect_status 2 "resume with load cases" "$bin" optimize "$(dirname "$0")/data/small_two_cases.toml" -o "$work/cases" --resume
expect_in "$work/err.txt" "--resume is not available for a scene with several load cases" "load cases refuse --resume"
# A scene without [optimize] cannot be optimised, and says so.
expect_status 2 "optimize without [optimize]" "$bin" optimize "$scenes/cantilever.toml" -o "$work/x"
expect_in "$work/err.txt" "[optimize]" "missing [optimize] message"
# --magnification scales the deformed picture (the summary says by how much, as its caption
# does); the default is automatic; a value that is not a positive number is refused.
small=$(dirname "$0")/data/small_optimize.toml
magnification() { python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["deformed_magnification"])' "$1"; }
expect_status 0 "magnification" "$bin" optimize "$small" -o "$work/magnified" --quiet --pictures-every 0 --magnification 37
[ "$(magnification "$work/magnified/summary.json")" = 37.0 ] || fail "--magnification 37: the summary says $(magnification "$work/magnified/summary.json")"
expect_status 0 "automatic magnification" "$bin" optimize "$small" -o "$work/automatic" --quiet --pictures-every 0
automatic=$(magnification "$work/automatic/summary.json")
python3 -c "import sys; m = float(sys.argv[1]); sys.exit(not (m >= 1 and m != 37))" "$automatic" ||
  fail "the automatic magnification is $automatic"
cmp -s "$work/magnified/deformed.png" "$work/automatic/deformed.png" && fail "--magnification 37 drew the automatic picture"
for bad in 0 -2 abc; do
  expect_status 2 "magnification $bad" "$bin" optimize "$small" -o "$work/x" --magnification "$bad"
  expect_in "$work/err.txt" "--magnification $bad" "magnification $bad names the value"
done
# Every key of the settings tables, as the README lists them.
expect_status 0 "keys" "$bin" keys
expect_in "$work/out.txt" '| `tolerance` | 1e-6 | a number in (0, 1) |' "keys lists [solver] tolerance"
expect_status 0 "keys of one table" "$bin" keys optimize
expect_in "$work/out.txt" '| `target_mass_ratio` | required |' "keys optimize"
expect_status 2 "keys of no table" "$bin" keys solvr
expect_in "$work/err.txt" "keys solvr: no such settings table" "keys names the bad table"
# The summary echoes the settings the run read.
python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))["settings"]; sys.exit(not (s["solver"]["tolerance"] > 0 and s["lattice"]["spacing"] > 0 and "target_mass_ratio" in s["optimize"]))' \
  "$work/magnified/summary.json" || fail "summary.json settings"

# A 3D scene ([lattice] dimension = 3): the files of a 2D run with z beside x and y, k beside i and j.
expect_status 0 "3D bracket" "$bin" simulate "$scenes/3d/bracket.toml" -o "$work/solid" --quiet
for f in summary.json particles.csv state.vtu von_mises.png section_x.png section_y.png section_z.png; do [ -s "$work/solid/$f" ] || fail "3D: $f missing"; done
head -1 "$work/solid/particles.csv" | grep -q '^i,j,k,x0,y0,z0,ux,uy,uz,rotation_x,rotation_y,rotation_z,von_mises,hydrostatic$' ||
  fail "3D particles.csv header: $(head -1 "$work/solid/particles.csv")"
python3 -c 'import json, sys; j = json.load(open(sys.argv[1])); d = j["probes"]["arm_tip"]["displacement"]; sys.exit(not (j["dimension"] == 3 and j["valid"] and len(d) == 3 and d[1] < 0 and d[2] > 0))' \
  "$work/solid/summary.json" || fail "3D summary.json"
grep -q 'NumberOfComponents="3"' "$work/solid/state.vtu" || fail "3D state.vtu"
expect_status 0 "3D one thread" "$bin" simulate "$scenes/3d/bracket.toml" -o "$work/solid1" --threads 1 --quiet
cmp -s "$work/solid/particles.csv" "$work/solid1/particles.csv" || fail "3D particles.csv differs between 1 and 2 threads"
# A 3D dynamic analysis: probes.csv with the z displacement too.
sed 's/^kinematics = "finite"/kinematics = "finite"\nanalysis = "dynamic"\nend_time = 2e-4\noutput_interval = 5e-5/' \
  "$scenes/3d/bracket.toml" > "$work/dynamic3d.toml"
expect_status 0 "3D dynamic" "$bin" simulate "$work/dynamic3d.toml" -o "$work/dynamic3d" --quiet
head -1 "$work/dynamic3d/probes.csv" | grep -q '^time,arm_tip_ux,arm_tip_uy,arm_tip_uz$' ||
  fail "3D probes.csv header: $(head -1 "$work/dynamic3d/probes.csv")"
[ "$(wc -l < "$work/dynamic3d/probes.csv")" -eq 6 ] || fail "3D probes.csv: $(wc -l < "$work/dynamic3d/probes.csv") lines, expected 6"
# Boxes of the wrong dimension, and what a 3D scene does not do yet, are input errors that say so.
sed 's/^boxes = \[\[0, 0, 0, 0.012, 0.096, 0.036\], /boxes = [[0, 0, 0.012, 0.096], /' "$scenes/3d/bracket.toml" > "$work/box4.toml"
expect_status 2 "3D scene with a 2D box" "$bin" simulate "$work/box4.toml" -o "$work/x"
expect_in "$work/err.txt" "[xmin, ymin, zmin, xmax, ymax, zmax]" "3D scene with a 2D box"
sed "s/^boxes = .*/boxes = [[0, 0, 0, 1, 0.5, 0.1]]/" "$scenes/cantilever.toml" > "$work/box6.toml"
grep -q '0, 0, 0, 1, 0.5, 0.1' "$work/box6.toml" || fail "box6.toml: the sed did not apply"
expect_status 2 "2D scene with a 3D box" "$bin" simulate "$work/box6.toml" -o "$work/x"
expect_in "$work/err.txt" "dimension = 3" "2D scene with a 3D box"
# A 3D design: the files of a 2D design, the solid's surface for design.stl, the rendered views.
expect_status 0 "3D optimize" "$bin" optimize "$(dirname "$0")/data/small_optimize_3d.toml" -o "$work/design3d" --quiet
for f in summary.json history.csv final_particles.csv final.vtu design.stl design_smooth.stl topology.png deformed.png \
  section_x.png section_y.png section_z.png relative_std.png evolution.png stages.pvd; do
  [ -s "$work/design3d/$f" ] || fail "3D optimize: $f missing"
done
head -1 "$work/design3d/final_particles.csv" | grep -q '^i,j,k,x0,y0,z0,' || fail "3D final_particles.csv header"
expect_status 0 "3D export stl" "$bin" export "$work/design3d" --format stl -o "$work"
cmp -s "$work/design.stl" "$work/design3d/design.stl" || fail "3D export --format stl differs from the run's design.stl"
expect_status 2 "3D export svg" "$bin" export "$work/design3d" --format svg -o "$work"
expect_in "$work/err.txt" "a 3D design is exported as a closed surface: --format stl" "3D export svg"
expect_status 0 "3D export stl --smooth" "$bin" export "$work/design3d" --format stl --smooth -o "$work"
cmp -s "$work/design_smooth.stl" "$work/design3d/design_smooth.stl" || fail "3D export --smooth differs from the run's design_smooth.stl"
# What a 3D [optimize] table does not take: the square lattice's shapes and printed von Mises form.
{ cat "$scenes/3d/design_cantilever.toml"; printf 'frozen_circles = [[0.1, 0.04, 0.01]]\n'; } > "$work/circle3d.toml"
expect_status 2 "3D frozen circles" "$bin" optimize "$work/circle3d.toml" -o "$work/x"
expect_in "$work/err.txt" "no frozen circles or polygons in a 3D scene" "3D frozen circles"
sed 's/^filter_radius = 0.01 .*/filter_radius = 0.01\nfrozen = [[0, 0, 0.1, 0.02]]/' "$scenes/3d/design_cantilever.toml" > "$work/frozen4.toml"
grep -q '^frozen = ' "$work/frozen4.toml" || fail "frozen4.toml: the sed did not apply"
expect_status 2 "3D frozen box of four numbers" "$bin" optimize "$work/frozen4.toml" -o "$work/x"
expect_in "$work/err.txt" "[xmin, ymin, zmin, xmax, ymax, zmax]" "3D frozen box of four numbers"
{ cat "$scenes/case1_cantilever.toml" | sed '/^symmetry/d'; } > "$work/sym2d.toml"
grep -q '^\[optimize\]' "$work/sym2d.toml" || fail "sym2d.toml: case1_cantilever.toml has no [optimize]"
sed -i 's/^\[optimize\]$/[optimize]\nsymmetry = "xz"/' "$work/sym2d.toml"
expect_status 2 "2D scene with symmetry xz" "$bin" optimize "$work/sym2d.toml" -o "$work/x"
expect_in "$work/err.txt" "a mirror normal to z is the cubic lattice's" "2D scene with symmetry xz"
sed 's/^dimension = 3/dimension = 4/' "$scenes/3d/bracket.toml" > "$work/dim4.toml"
expect_status 2 "dimension 4" "$bin" simulate "$work/dim4.toml" -o "$work/x"
expect_in "$work/err.txt" "dimension" "dimension 4"

finish CLI
