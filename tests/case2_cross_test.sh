#!/usr/bin/env bash
# The paper's Case 2 under finite kinematics: the designs for the small (2.1) and the large (2.3)
# load, each analysed under both loads by the engine and by CalculiX NLGEOM
# (tools/case2_cross_evaluation.sh). Each design must deflect least under its own load, by both,
# and the README's table must say what was computed. With SCENES = scenes/3d, the 3D pair (the
# README's rows "3D Case 2.1" and "3D Case 2.3" and its sentence "In 3D each performs best ...").
# usage: case2_cross_test.sh BUILD_DIR SOURCE_DIR WORK_DIR [SCENES]
set -u
build=$1 source_dir=$2 work=$3 scenes=${4:-scenes}
label=""
[ "$scenes" = scenes/3d ] && label="3D "
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "$0")/test_helpers.sh"
if ! command -v ccx > /dev/null; then
  if [ "${MPSTOPO_NO_SKIP:-0}" = 1 ]; then echo "FAIL: no ccx (CalculiX), and MPSTOPO_NO_SKIP=1"; exit 1; fi
  echo "SKIP: no ccx (CalculiX: apt-get install calculix-ccx)"
  exit 77
fi
(cd "$source_dir" && tools/case2_cross_evaluation.sh "$build" "$work" "$scenes") > "$work/table.txt" 2> "$work/err.txt" ||
  { cat "$work/err.txt"; fail "tools/case2_cross_evaluation.sh"; finish "Case 2"; }
cat "$work/table.txt"
# Each design best under its own load; and the README's table of these deflections and its
# margins (by how much each design is better under its own load, of the other design's
# deflection) what was computed, to the digits shown.
python3 - "$work" "$source_dir/README.md" "$label" <<'PY' || fail "the ${label}Case 2 cross-evaluation"
import json, re, sys
work, readme, label = sys.argv[1], open(sys.argv[2]).read(), sys.argv[3]
uy = {}  # mm
for d in (1, 3):
    for l in (1, 3):
        j = json.load(open("%s/evaluate_design%d_load%d.json" % (work, d, l)))
        uy[("engine", d, l)] = 1e3 * abs(j["probes"]["load"][1])
        uy[("calculix", d, l)] = 1e3 * abs(j["calculix"]["probes"]["load"][1])
bad = []
for solver in ("engine", "calculix"):
    for load, other in ((1, 3), (3, 1)):
        own, foreign = uy[(solver, load, load)], uy[(solver, other, load)]
        print("%s, load of case2_%d: its own design deflects %.6g mm, the other %.6g mm (%+.1f %%)"
              % (solver, load, own, foreign, 100 * (foreign / own - 1)))
        if not own < foreign: bad.append("not best under its own load: %s under load %d" % (solver, load))
def same(text, value):
    decimals = len(text.split(".")[1]) if "." in text else 0
    return abs(float(text) - value) <= 0.5 * 10 ** -decimals + 1e-12
for d in (1, 3):
    row = re.search(r"^\| %sCase 2\.%d \| (.*) \|\s*$" % (re.escape(label), d), readme, re.M)
    if not row:
        bad.append("README.md: no row for the %sCase 2.%d design" % (label, d))
        continue
    cells = re.findall(r"([\d.]+) / ([\d.]+) mm", row.group(1))
    if len(cells) != 2:
        bad.append("README.md: the Case 2.%d row: %s" % (d, row.group(1)))
        continue
    for (engine, calculix), load in zip(cells, (1, 3)):
        for text, solver in ((engine, "engine"), (calculix, "calculix")):
            if not same(text, uy[(solver, d, load)]):
                bad.append("README.md: design 2.%d under load 2.%d, %s: %s mm, computed %.5g mm" % (d, load, solver, text, uy[(solver, d, load)]))
lead = "In 3D each" if label else "Each"
m = re.search(lead + r" performs best under its own load \(by ([\d.]+) % and ([\d.]+) %; CalculiX: ([\d.]+) % and ([\d.]+) %\)", readme)
if not m:
    bad.append("README.md: no sentence '%s performs best under its own load (by ...)'" % lead)
else:
    for k, (solver, load, other) in enumerate((("engine", 1, 3), ("engine", 3, 1), ("calculix", 1, 3), ("calculix", 3, 1))):
        own, foreign = uy[(solver, load, load)], uy[(solver, other, load)]
        margin = 100 * (foreign - own) / foreign
        if not same(m.group(k + 1), margin):
            bad.append("README.md: %s margin under load 2.%d: %s %%, computed %.3g %%" % (solver, load, m.group(k + 1), margin))
for b in bad: print("FAIL: " + b)
sys.exit(1 if bad else 0)
PY
finish "${label}Case 2 cross-evaluation"
