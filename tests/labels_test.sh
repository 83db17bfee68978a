#!/usr/bin/env bash
# Every doctest case of the "slow" and "optimised_only" suites carries its label in CTest, so that
# the sanitizer and portable runs leave it out as the suite says. (The label discovery loses the
# label of a case whose name has a comma: it happened twice before this test.)
# Usage: labels_test.sh <mpstopo_tests> <build dir>
set -euo pipefail
tests="$1"
build="$2"
suites=$("$tests" --list-test-cases --test-suite=slow,optimised_only --no-intro --no-version |
  grep -v '^\[doctest\]\|^=====' || true)
labelled=$(ctest --test-dir "$build" -N -L 'slow|optimised_only' | sed -n 's/^ *Test *#[0-9]*: unit: *//p')
status=0
count=0
while IFS= read -r name; do
  [ -z "$name" ] && continue
  count=$((count + 1))
  if ! grep -qxF -- "$name" <<<"$labelled"; then
    echo "not labelled in CTest (a comma in its name?): $name"
    status=1
  fi
done <<<"$suites"
[ "$count" -gt 0 ] || { echo "no case of the slow or optimised_only suites listed"; exit 1; }
[ $status -eq 0 ] && echo "$count cases of the slow and optimised_only suites, each labelled"
exit $status
