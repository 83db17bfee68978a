#!/usr/bin/env bash
# The paper's Case 2 under finite kinematics: the designs for the small (2.1) and the large (2.3)
# load, each analysed under both loads by the engine and by CalculiX NLGEOM
# (tools/case2_cross_evaluation.sh). Each design must deflect least under its own load, by both.
# usage: case2_cross_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -u
build=$1 source_dir=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "$0")/test_helpers.sh"
if ! command -v ccx > /dev/null; then
  if [ "${MPSTOPO_NO_SKIP:-0}" = 1 ]; then echo "FAIL: no ccx (CalculiX), and MPSTOPO_NO_SKIP=1"; exit 1; fi
  echo "SKIP: no ccx (CalculiX: apt-get install calculix-ccx)"
  exit 77
fi
(cd "$source_dir" && tools/case2_cross_evaluation.sh "$build" "$work") > "$work/table.txt" 2> "$work/err.txt" ||
  { cat "$work/err.txt"; fail "tools/case2_cross_evaluation.sh"; finish "Case 2"; }
cat "$work/table.txt"
python3 - "$work" <<'PY' || fail "a design is not the best under its own load"
import json, sys
work = sys.argv[1]
uy = {}
for d in (1, 3):
    for l in (1, 3):
        j = json.load(open("%s/evaluate_design%d_load%d.json" % (work, d, l)))
        uy[("engine", d, l)] = abs(j["probes"]["load"][1])
        uy[("calculix", d, l)] = abs(j["calculix"]["probes"]["load"][1])
bad = []
for solver in ("engine", "calculix"):
    for load, other in ((1, 3), (3, 1)):
        own, foreign = uy[(solver, load, load)], uy[(solver, other, load)]
        print("%s, load of case2_%d: its own design deflects %.6g m, the other %.6g m (%+.1f %%)"
              % (solver, load, own, foreign, 100 * (foreign / own - 1)))
        if not own < foreign: bad.append("%s under load %d" % (solver, load))
if bad:
    print("not best under its own load: " + ", ".join(bad))
    sys.exit(1)
PY
finish "Case 2 cross-evaluation"
