#!/usr/bin/env bash
# The package as a consumer sees it. Installs a build (default build/portable) into a temporary
# prefix; builds examples/ there as an outside project with find_package(mpstopo MAJOR.MINOR) and runs
# them (tests/examples_test.sh); checks that the package refuses a version it is not; and
# builds and runs a parent project that add_subdirectory()s mpstopo, which must keep its own build type
# and flags. Exits non-zero naming the first check that fails.
set -euo pipefail
cd "$(dirname "$0")/.."
source_dir=$PWD
build=${1:-build/portable}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "check_install: FAIL: $*" >&2; exit 1; }
# The version the package is (project(VERSION) in CMakeLists.txt), and the next minor one, which
# it is not.
version=$(sed -nE 's/^project\(mpstopo VERSION ([0-9]+)\.([0-9]+)\.[0-9]+.*/\1.\2/p' CMakeLists.txt)
[ -n "$version" ] || fail "no project(mpstopo VERSION ...) in CMakeLists.txt"
next=$(echo "$version" | awk -F. '{ print $1 "." $2 + 1 }')
grep -q "find_package(mpstopo $version REQUIRED)" examples/CMakeLists.txt ||
  fail "examples/CMakeLists.txt does not ask for mpstopo $version"

prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log" || fail "cmake --install $build"
for f in include/mpstopo/mpstopo.h include/mpstopo/mpstopo_io.h include/mpstopo/version.h \
         include/mpstopo/kernels/force_kernels_simd.h include/mpstopo/engine/model/body.h \
         include/mpstopo/engine/io/scene.h bin/mpstopo share/doc/mpstopo/LICENSE share/doc/mpstopo/MODEL.md; do
  [ -e "$prefix/$f" ] || fail "the install has no $f"
done
config=$(find "$prefix" -name mpstopoConfig.cmake) || true
[ -n "$config" ] || fail "the install has no mpstopoConfig.cmake"
[ -e "$(dirname "$config")/mpstopoConfigVersion.cmake" ] || fail "the install has no version file"
[ -e "$prefix/include/mpstopo/tests" ] && fail "the install exposes tests/"
[ -e "$prefix/include/mpstopo/tools" ] && fail "the install exposes tools/"
# The faces include every installed header and nothing that is not installed: the examples below
# build (nothing missing), and no installed header lies outside what the faces include.
faces="mpstopo mpstopo_io"
[ -e "$prefix/include/mpstopo/mpstopo_distributed.h" ] && faces="$faces mpstopo_distributed"  # built with PETSc
for face in $faces; do
  echo "#include <mpstopo/$face.h>" > "$tmp/$face.cpp"
  c++ -std=c++20 -M -I"$prefix/include" -I"$prefix/include/mpstopo" -I/usr/include/eigen3 "$tmp/$face.cpp" \
    > "$tmp/$face.deps" || fail "<mpstopo/$face.h> does not compile against the install alone"
done
# The weight of the face: <mpstopo/mpstopo.h> pulls at most 25 of the project's headers (itself and
# version.h counted), the body, its conditions, the solvers and the optimiser with their settings.
face_budget=25
face_headers=$(tr ' \\' '\n\n' < "$tmp/mpstopo.deps" | grep "^$prefix/include/mpstopo/" | sort -u | wc -l)
[ "$face_headers" -le "$face_budget" ] ||
  fail "<mpstopo/mpstopo.h> pulls $face_headers of the project's headers, more than $face_budget"
cat "$tmp"/*.deps | tr ' \\' '\n\n' | grep -o "include/mpstopo/engine/.*" | sort -u > "$tmp/included"
(cd "$prefix" && find include/mpstopo/engine -name '*.h' | sort) > "$tmp/installed"
extra=$(comm -13 "$tmp/included" "$tmp/installed")
[ -z "$extra" ] || fail "the install has headers that no face includes (internals): $extra"
echo "check_install: installed into a temporary prefix: $(find "$prefix" -type f | wc -l) files, $(wc -l < "$tmp/installed") engine headers, all of them the faces'; <mpstopo/mpstopo.h> pulls $face_headers of the project's headers (at most $face_budget)"

# The examples as an outside project against the installed package, in their default build type.
cmake -S examples -B "$tmp/examples" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" > "$tmp/examples.log" ||
  { cat "$tmp/examples.log"; fail "configuring examples/ against the installed package"; }
cmake --build "$tmp/examples" > "$tmp/examples_build.log" ||
  { cat "$tmp/examples_build.log"; fail "building examples/ against the installed package"; }
tests/examples_test.sh "$tmp/examples/embed_cantilever" "$tmp/examples/optimize_stages" "$prefix/bin/mpstopo" \
  "$source_dir/scenes" "$tmp/work" || fail "the examples built against the package"

# mpstopo::io from the package: a scene file read, built and solved by an outside program.
mkdir -p "$tmp/io_consumer"
cat > "$tmp/io_consumer/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(io_consumer LANGUAGES CXX)
find_package(mpstopo $version REQUIRED)
add_executable(read_scene read_scene.cpp)
target_link_libraries(read_scene PRIVATE mpstopo::io)
CMAKE
cat > "$tmp/io_consumer/read_scene.cpp" <<'CPP'
#include <mpstopo/mpstopo_io.h>
#include <cstdio>
int main(int, char** argv) {
  const mpstopo::Scene scene = mpstopo::load_scene(argv[1]);
  mpstopo::Body<double, 2> body = mpstopo::build_body<double>(scene);
  const auto probes = mpstopo::select_probes(scene, body);
  const mpstopo::StaticResult r = mpstopo::solve_static(body, scene.solver.statics);
  std::printf("%s %zu particles, converged %d, %s uy = %.9g m\n", mpstopo::version, body.size(), r.converged,
              probes[0].name.c_str(), mpstopo::probe_displacement(body, probes[0])[1]);
  return r.converged ? 0 : 1;
}
CPP
cmake -S "$tmp/io_consumer" -B "$tmp/io_consumer/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
  > "$tmp/io_consumer.log" 2>&1 && cmake --build "$tmp/io_consumer/build" >> "$tmp/io_consumer.log" 2>&1 ||
  { cat "$tmp/io_consumer.log"; fail "an outside program linking mpstopo::io"; }
"$tmp/io_consumer/build/read_scene" "$source_dir/scenes/cantilever.toml" || fail "the mpstopo::io program"

# A version the package is not: $version.x does not satisfy a request for $next.
mkdir -p "$tmp/too_new"
cat > "$tmp/too_new/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(too_new LANGUAGES CXX)
find_package(mpstopo $next REQUIRED)
CMAKE
if cmake -S "$tmp/too_new" -B "$tmp/too_new/build" -DCMAKE_PREFIX_PATH="$prefix" > "$tmp/too_new.log" 2>&1; then
  fail "find_package(mpstopo $next) accepted the installed $(grep -o 'PACKAGE_VERSION "[^"]*"' "$(dirname "$config")/mpstopoConfigVersion.cmake")"
fi

# add_subdirectory from a parent with no build type: mpstopo sets none, and its flags
# (-march=native, -Werror, the warnings) stay off the parent's own targets.
mkdir -p "$tmp/parent"
cat > "$tmp/parent/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(parent LANGUAGES CXX)
add_subdirectory("$source_dir" mpstopo)
add_executable(app "$source_dir/examples/embed_cantilever.cpp")
target_link_libraries(app PRIVATE mpstopo::engine)
CMAKE
cmake -S "$tmp/parent" -B "$tmp/parent/build" -G Ninja -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DMPSTOPO_TOOLS=OFF > "$tmp/parent.log" || { cat "$tmp/parent.log"; fail "configuring a parent project"; }
build_type=$(grep '^CMAKE_BUILD_TYPE:' "$tmp/parent/build/CMakeCache.txt" | cut -d= -f2)
[ -z "$build_type" ] || fail "add_subdirectory set the parent's build type to '$build_type'"
app=$(python3 -c "
import json
for e in json.load(open('$tmp/parent/build/compile_commands.json')):
    if e['file'].endswith('embed_cantilever.cpp'): print(e['command'])")
[ -n "$app" ] || fail "no compile command for the parent's own target"
for flag in -march=native -Werror -Wall; do
  case " $app " in *" $flag "*) fail "the parent's target is compiled with $flag: $app" ;; esac
done
for header in tests tools; do
  case "$app" in *"-I$source_dir "* | *"-I$source_dir/$header"*) fail "the parent sees the source root: $app" ;; esac
done
cmake --build "$tmp/parent/build" --target app > "$tmp/parent_build.log" 2>&1 ||
  { tail -30 "$tmp/parent_build.log"; fail "building the parent project"; }
"$tmp/parent/build/app" | grep -q '^tip uy = ' || fail "the parent's program"
# The parent's include tree holds the public headers, not the engine's internals.
tree=$tmp/parent/build/mpstopo/include/mpstopo
[ -e "$tree/engine/solve/static_solver.h" ] || fail "the parent's include tree has no engine/solve/static_solver.h"
[ -e "$tree/engine/solve/newton_step.h" ] && fail "the parent's include tree exposes engine/solve/newton_step.h"
echo "check_install: the parent's own target compiles as: $app"
echo "check_install: the package, the examples against it, and add_subdirectory: ok"
