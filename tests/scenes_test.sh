#!/usr/bin/env bash
# Every scene under scenes/ end to end, as a user runs it: the scenes with an [optimize] table
# optimised, the others simulated. Each exits 0 with summary.json "valid": true and the scene's
# units; an optimised design ends within 0.01 of its target mass ratio, in one piece.
# usage: scenes_test.sh MPSTOPO_BINARY SCENES_DIR WORK_DIR
set -u
bin=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "$0")/test_helpers.sh"
count=0
while IFS= read -r scene; do
  name=$(echo "${scene#"$scenes"/}" | tr / _)
  name=${name%.toml}
  if grep -q '^\[optimize\]' "$scene"; then
    expect_status 0 "$name" "$bin" optimize "$scene" -o "$work/$name" --quiet --pictures-every 0
  else
    expect_status 0 "$name" "$bin" simulate "$scene" -o "$work/$name" --quiet
  fi
  python3 - "$work/$name/summary.json" "$name" "$scene" <<'PY' || fail "$name: the summary"
import json, re, sys
j = json.load(open(sys.argv[1]))
bad = []
# units = "none": a dimensionless scene, whose summary and pictures name no unit.
none = re.search(r'^units\s*=\s*"none"', open(sys.argv[3]).read(), re.M) is not None
if j.get("units") != ("none" if none else "SI (m, N, Pa)"): bad.append("units %r" % j.get("units"))
if j.get("valid") is not True: bad.append("valid is %r (%s)" % (j.get("valid"), j.get("failure", j.get("stop_reason"))))
if "target_mass_ratio" in j:
    if abs(j["mass_ratio"] - j["target_mass_ratio"]) > 0.01:
        bad.append("mass ratio %g, target %g" % (j["mass_ratio"], j["target_mass_ratio"]))
    if j.get("connected") is not True: bad.append("the design is not in one piece")
if bad:
    print("%s: %s" % (sys.argv[2], "; ".join(bad)))
    sys.exit(1)
PY
  # A run's files are not needed once its summary is read: keep the work folder small.
  rm -rf "${work:?}/$name"
  count=$((count + 1))
done < <(find "$scenes" -name '*.toml' | sort)
[ "$count" -ge 40 ] || fail "only $count scenes found under $scenes"
finish "$count scenes'"
