#!/usr/bin/env python3
"""The README's error-against-resolution tables cannot drift from what the engine computes.

usage: readme_figures.py README.md docs/accuracy_sweep.csv FRESH.csv

1. FRESH.csv, written now by tools/accuracy_sweep for some of the depths, has the errors of
   docs/accuracy_sweep.csv (the file the README's tables come from) for those rows.
2. Every error the README's two tables show is that of docs/accuracy_sweep.csv, to the digits
   shown (the wall times are this machine's and are not compared).
"""
import csv
import re
import sys

readme_path, recorded_path, fresh_path = sys.argv[1:4]
failures = []


def rows_of(path):
    out = {}
    for r in csv.DictReader(open(path)):
        out[(r["case"], int(r["depth_particles"]), r["surface_correction"], r["kinematics"], r["precision"])] = r
    return out


recorded, fresh = rows_of(recorded_path), rows_of(fresh_path)
if not fresh:
    failures.append("the fresh sweep wrote no rows")
for key, r in fresh.items():
    if key not in recorded:
        failures.append("%s: not in %s" % (key, recorded_path))
        continue
    for column in ("error_x", "error_y", "error"):
        now, then = float(r[column]), float(recorded[key][column])
        if abs(now - then) > 1e-3 * abs(then) + 1e-7:
            failures.append("%s %s: %s now, %s in %s" % (key, column, now, then, recorded_path))

# The README's tables: each cell of a configuration column holds "<error> %, <time> s", and the
# large-deflection cells two of them, PL^2/EI = 1 | PL^2/EI = 3.
text = open(readme_path).read()
section = text[text.index("### Error against resolution"):text.index("Which settings to pick:")]
tables = [t for t in re.split(r"\n\n", section) if t.lstrip().startswith("| particles through the depth")]
if len(tables) != 2:
    failures.append("expected the two tables of 'Error against resolution', found %d" % len(tables))
    tables = []
linear_columns = [("directional", "small", "double"), ("none", "small", "double"),
                  ("directional", "small", "float"), ("directional", "finite", "double")]
large_columns = [("directional", "finite", "double"), ("none", "finite", "double"),
                 ("directional", "finite", "float"), ("directional", "small", "double")]
number = re.compile(r"([+\u2212-]?)(\d+(?:\.(\d+))?) %")
checked = 0
for t, table in enumerate(tables):
    for line in table.strip().splitlines()[2:]:
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        depth = int(cells[0])
        if t == 0:
            groups = [[c] for c in cells[2:]]
            cases = ["linear_cantilever"]
        else:
            groups = [re.split(r"\\\|", c) for c in cells[1:]]
            cases = ["elastica_1", "elastica_3"]
        columns = linear_columns if t == 0 else large_columns
        for (correction, kinematics, precision), group in zip(columns, groups):
            for case, cell in zip(cases, group):
                m = number.search(cell)
                if not m:
                    failures.append("README: no error in the cell '%s'" % cell)
                    continue
                shown = float(m.group(2)) * (-1 if m.group(1) in ("-", "\u2212") else 1)
                decimals = len(m.group(3) or "")
                key = (case, depth, correction, kinematics, precision)
                if key not in recorded:
                    failures.append("README: %s has no row in %s" % (key, recorded_path))
                    continue
                r = recorded[key]
                # The linear beam's table shows the deflection's signed error, the other |error|.
                value = 100 * (float(r["error_y"]) if t == 0 else float(r["error"]))
                if abs(shown - value) > 0.5 * 10 ** -decimals + 1e-9:
                    failures.append("README: %s shows %s, %s has %.4g %%" % (key, m.group(0), recorded_path, value))
                checked += 1
if checked < 40:
    failures.append("only %d README cells checked" % checked)
for f in failures:
    print("FAIL: " + f)
if failures:
    sys.exit(1)
print("the README's %d error figures are docs/accuracy_sweep.csv's, and %d rows of it computed again agree"
      % (checked, len(fresh)))
