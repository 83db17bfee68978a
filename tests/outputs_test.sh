#!/usr/bin/env bash
# What a user takes from an optimisation into other programs: the .vtu files opened with VTK's
# reader, the DXF outline with ezdxf, the SVG with an XML parser and the STL solid read plainly
# (tests/check_outputs.py), `mpstopo export`, and the progress lines.
# Usage: outputs_test.sh MPSTOPO_BINARY SOURCE_DIR
set -u
mpstopo=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$src/tests/test_helpers.sh"
python=/usr/bin/python3  # Debian's, with python3-vtk9 and python3-ezdxf (tools/setup.sh)
if ! "$python" -c "import vtkmodules.vtkIOXML, ezdxf" 2> /dev/null; then
  echo "SKIP: $python has no vtk or ezdxf module (tools/setup.sh installs python3-vtk9, python3-ezdxf)"
  # CI installs them (.ci/run sets MPSTOPO_NO_SKIP=1): there a skip would hide a broken setup.
  [ "${MPSTOPO_NO_SKIP:-0}" = 1 ] && exit 1
  exit 77
fi

scene=$src/tests/data/small_optimize.toml
expect_status 0 "optimize" "$mpstopo" optimize "$scene" -o "$work/run" --pictures-every 5 --figures png,svg,pdf
# Not a terminal: one plain line a stage, with the time and, while the mass falls, an estimate.
grep -q "^stage    3  mass ratio .* s, about [0-9]* s to the target$" "$work/err.txt" ||
  fail "progress: no line for stage 3 with an estimate: $(head -c 600 "$work/err.txt")"
grep -q $'\r' "$work/err.txt" && fail "progress: carriage returns in a log that is not a terminal"
for f in final.vtu design.svg design.dxf design.stl deformed.png deformed.svg deformed.pdf evolution.png; do [ -s "$work/run/$f" ] || fail "optimize wrote no $f"; done

expect_status 0 "export --smooth" "$mpstopo" export "$work/run" --format dxf --smooth -o "$work"
expect_in "$work/err.txt" "cells -> $work/design.dxf" "export names its file"
# Supports: the two columns at x < 0 (20 cells); the load: one column, two rows (2 cells).
"$python" "$src/tests/check_outputs.py" "$work/run" "$work/design.dxf" '{"1": 0, "2": 2, "3": 20}' \
  > "$work/check.txt" 2>&1 || fail "check_outputs.py: $(grep -v '^ok' "$work/check.txt")"
cat "$work/check.txt"

# An export rewrites the run's own files the same way the run wrote them.
cp "$work/run/design.stl" "$work/before.stl"
expect_status 0 "export stl" "$mpstopo" export "$work/run" --format stl
cmp -s "$work/before.stl" "$work/run/design.stl" || fail "export --format stl differs from the run's design.stl"

expect_status 0 "optimize --verbose" "$mpstopo" optimize "$scene" -o "$work/verbose" --verbose
expect_in "$work/err.txt" "Krylov iterations" "--verbose prints the solve's detail"
expect_status 0 "optimize --quiet" "$mpstopo" optimize "$scene" -o "$work/quiet" --quiet
[ -s "$work/err.txt" ] && fail "--quiet printed: $(head -c 300 "$work/err.txt")"

expect_status 2 "--figures gif" "$mpstopo" optimize "$scene" -o "$work/gif" --figures png,gif
expect_in "$work/err.txt" "--figures png,gif: expected a comma-separated list of png, svg, pdf" "names the bad format"
expect_status 2 "export of a folder without a run" "$mpstopo" export "$work/nothing" --format svg
expect_in "$work/err.txt" "summary.json: cannot open it" "export names the missing summary"
expect_status 2 "export --format pdf" "$mpstopo" export "$work/run" --format pdf
expect_in "$work/err.txt" "--format pdf: expected svg, dxf or stl" "export names the bad format"
expect_status 2 "export stl --smooth" "$mpstopo" export "$work/run" --format stl --smooth
echo "i,j,x0" > "$work/run/final_particles.csv.bad"
mv "$work/run/final_particles.csv.bad" "$work/run/final_particles.csv"
echo "x" >> "$work/run/final_particles.csv"
expect_status 2 "export of a damaged final_particles.csv" "$mpstopo" export "$work/run" --format svg
expect_in "$work/err.txt" "final_particles.csv:2: expected a row starting with the cell indices" "export names the damaged file and line"

# A 3D run's state.vtu (VTK_VOXEL cells) read by VTK against its particles.csv.
expect_status 0 "3D simulate" "$mpstopo" simulate "$src/scenes/3d/bracket.toml" -o "$work/solid" --quiet
"$python" "$src/tests/check_vtu_3d.py" "$work/solid" > "$work/check3d.txt" 2>&1 ||
  fail "check_vtu_3d.py: $(grep -v '^ok' "$work/check3d.txt")"
cat "$work/check3d.txt"

# A 3D design: final.vtu read by VTK against final_particles.csv, and design.stl judged by admesh
# (an independent STL checker): one part, no disconnected facet, nothing it has to fix, and the
# volume of the cells.
expect_status 0 "3D optimize" "$mpstopo" optimize "$src/tests/data/small_optimize_3d.toml" -o "$work/design3d" --quiet
"$python" "$src/tests/check_vtu_3d.py" "$work/design3d" final_particles.csv final.vtu > "$work/check3d.txt" 2>&1 ||
  fail "check_vtu_3d.py of the 3D design: $(grep -v '^ok' "$work/check3d.txt")"
cat "$work/check3d.txt"
if command -v admesh > /dev/null; then
  for stl in design.stl design_smooth.stl; do
  admesh "$work/design3d/$stl" > "$work/admesh.txt" 2>&1 || fail "admesh could not read $stl"
  for line in "Number of parts       :     1" "Total disconnected facets        :     0                   0" \
    "Edges fixed           :     0" "Facets reversed       :     0" "Normals fixed         :     0" \
    "Degenerate facets     :     0" "Backwards edges       :     0"; do
    grep -qF "$line" "$work/admesh.txt" || fail "admesh on the 3D $stl: no '$line' in: $(cat "$work/admesh.txt")"
  done
  # The enclosed volume from the STL's own triangles (admesh prints it to six decimals only).
  cells=$(($(wc -l < "$work/design3d/final_particles.csv") - 1))
  if "$python" - "$work/design3d/$stl" "$cells" > "$work/volume.txt" 2>&1 <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
count = struct.unpack_from("<I", data, 80)[0]
volume = 0.0
for t in range(count):
    v = struct.unpack_from("<12f", data, 84 + 50 * t)[3:]
    a, b, c = v[0:3], v[3:6], v[6:9]
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6
want = int(sys.argv[2]) * 0.005 ** 3
print(f"{volume:.9g} m^3 against {want:.9g} m^3 of the cells")
# The cells' surface holds their volume to the float coordinates' rounding and the splits of edges
# (1e-4); the smooth one is made to hold it to 1e-3 (engine/model/smooth_surface.h).
sys.exit(0 if abs(volume - want) <= (1e-4 if sys.argv[1].endswith("/design.stl") else 2e-3) * want else 1)
PY
  then
    echo "ok   the 3D $stl: one closed part (admesh), enclosing $(cat "$work/volume.txt")"
  else
    fail "the 3D $stl encloses $(cat "$work/volume.txt")"
  fi
  done
else
  echo "SKIP: no admesh (tools/setup.sh installs it)"
  [ "${MPSTOPO_NO_SKIP:-0}" = 1 ] && fail "no admesh in CI"
fi
finish outputs
