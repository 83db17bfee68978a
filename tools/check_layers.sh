#!/usr/bin/env bash
# Checks the layering of engine/: a file includes only its own layer and the layers below it
# (kernels < model < solve < optimize < io < distributed), nothing outside io/ includes a TOML,
# JSON or PNG header, and nothing outside distributed/ a PETSc or MPI one. Exits 1 naming every
# include that breaks the rule.
set -euo pipefail
cd "$(dirname "$0")/.."
rank() {
  case "$1" in
    kernels) echo 0 ;; model) echo 1 ;; solve) echo 2 ;; optimize) echo 3 ;; io) echo 4 ;; distributed) echo 5 ;;
    *) echo 9 ;;
  esac
}
status=0
for file in kernels/*.h engine/model/* engine/solve/* engine/optimize/* engine/io/* engine/distributed/*; do
  case "$file" in kernels/*) layer=kernels ;; *) layer=$(echo "$file" | cut -d/ -f2) ;; esac
  own=$(rank "$layer")
  while IFS= read -r line; do
    target=$(echo "$line" | sed -E 's/.*#include "((engine\/)?([a-z]+)\/.*)".*/\3/')
    if [ "$(rank "$target")" -gt "$own" ]; then
      echo "$file: includes a higher layer: $line"
      status=1
    fi
  done < <(grep -E '^#include "(engine/[a-z]+|kernels)/' "$file" || true)
  if [ "$layer" != io ] && grep -qE '^#include <(toml\+\+|nlohmann|png)' "$file"; then
    echo "$file: outside io/, includes a file-format library"
    status=1
  fi
  if [ "$layer" != distributed ] && grep -qE '^#include <(petsc|mpi)' "$file"; then
    echo "$file: outside distributed/, includes PETSc or MPI"
    status=1
  fi
done
[ "$status" -eq 0 ] && echo "layers: every include points down"
exit "$status"
