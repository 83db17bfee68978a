#!/usr/bin/env bash
# examples_test.sh EMBED_CANTILEVER OPTIMIZE_STAGES MPSTOPO SCENES WORK
# The cantilever built from code (examples/embed_cantilever.cpp) against the same scene run by the
# program (scenes/cantilever.toml): the tip deflections agree to 6 significant digits. The
# stage-by-stage example reaches its target mass and prints a line per stage.
set -euo pipefail
embed=$1 stages=$2 bin=$3 scenes=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

line=$("$embed") || fail "embed_cantilever exited $?"
echo "$line"
[[ $line =~ ^tip\ uy\ =\ (-?[0-9.e+-]+)\ m$ ]] || fail "embed_cantilever printed '$line', expected 'tip uy = <value> m'"
from_code=${BASH_REMATCH[1]}
"$bin" simulate "$scenes/cantilever.toml" -o "$work/cantilever" --quiet || fail "mpstopo simulate exited $?"
from_scene=$(python3 -c "import json; print(repr(json.load(open('$work/cantilever/summary.json'))['probes']['tip']['displacement'][1]))")
echo "mpstopo simulate: tip uy = $from_scene m"
python3 - "$from_code" "$from_scene" <<'PY' || fail "the two tip deflections differ in the first 6 digits"
import sys
a, b = float(sys.argv[1]), float(sys.argv[2])
sys.exit(0 if f"{a:.5e}" == f"{b:.5e}" and a != 0 else 1)
PY

"$stages" > "$work/stages.txt" || fail "optimize_stages exited $?"
tail -1 "$work/stages.txt"
[ "$(grep -c '^stage ' "$work/stages.txt")" -ge 5 ] || fail "optimize_stages printed fewer than 5 stages"
grep -Eq 'at mass ratio 0\.(49|50|51)' "$work/stages.txt" || fail "optimize_stages did not reach mass ratio 0.5"
echo "examples: ok"
