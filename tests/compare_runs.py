#!/usr/bin/env python3
"""Compares two `mpstopo simulate` folders: the same cells in the same order, the first probe's
displacement within REL relative (REL "-": no probe check, for a probe whose mean displacement is
zero by symmetry), every particle's displacement within SPREAD of the largest and its stresses
(von Mises, hydrostatic) within SPREAD of the largest von Mises stress; the same bond count, and
stability limits within 2 %: each is a power iteration's estimate from its own start, and the
limit carries a margin of 2 % for the estimate's shortfall (engine/solve/frequencies.h).

usage: compare_runs.py REFERENCE RUN [REL] [SPREAD]; exits 1 naming what differs."""
import csv
import json
import math
import sys


def load(folder):
    with open(folder + "/particles.csv") as f:
        rows = list(csv.DictReader(f))
    with open(folder + "/summary.json") as f:
        return json.load(f), rows


reference, run = sys.argv[1], sys.argv[2]
rel_limit = sys.argv[3] if len(sys.argv) > 3 else "1e-6"
spread_limit = float(sys.argv[4]) if len(sys.argv) > 4 else 1e-5
ref_summary, ref_rows = load(reference)
summary, rows = load(run)
problems = []
cells = [k for k in ("i", "j", "k") if k in ref_rows[0]]
if len(rows) != len(ref_rows) or any(any(a[c] != b[c] for c in cells) for a, b in zip(ref_rows, rows)):
    problems.append("the particles are not the reference's cells in the reference's order")
else:
    keys = [k for k in ref_rows[0] if k.startswith("u")]
    largest = max(math.sqrt(sum(float(r[k]) ** 2 for k in keys)) for r in ref_rows)
    spread = max(abs(float(a[k]) - float(b[k])) for a, b in zip(ref_rows, rows) for k in keys)
    if not spread <= spread_limit * largest:
        problems.append(f"a displacement differs by {spread:.3e}, {spread / largest:.2e} of the largest")
    largest_stress = max(float(r["von_mises"]) for r in ref_rows)
    stress_spread = max(abs(float(a[k]) - float(b[k])) for a, b in zip(ref_rows, rows)
                        for k in ("von_mises", "hydrostatic"))
    if not stress_spread <= spread_limit * largest_stress:
        problems.append(f"a stress differs by {stress_spread:.3e}, {stress_spread / largest_stress:.2e} "
                        "of the largest von Mises stress")
    if rel_limit != "-":
        probe = next(iter(ref_summary["probes"]))
        want = ref_summary["probes"][probe]["displacement"]
        got = summary["probes"][probe]["displacement"]
        norm = math.sqrt(sum(x * x for x in want))
        rel = math.sqrt(sum((x - y) ** 2 for x, y in zip(want, got))) / norm
        if not rel <= float(rel_limit):
            problems.append(f"probe {probe}: {got} against {want} ({rel:.2e} relative)")
if summary.get("bonds") != ref_summary.get("bonds"):
    problems.append(f"{summary.get('bonds')} bonds against {ref_summary.get('bonds')}")
limit, ref_limit = summary.get("stability_limit"), ref_summary.get("stability_limit")
if limit is None or not abs(limit - ref_limit) <= 0.02 * ref_limit:
    problems.append(f"stability limit {limit} against {ref_limit}")
if not summary.get("valid"):
    problems.append(f"not valid: {summary.get('failure')}")
for p in problems:
    print(f"{run}: {p}")
sys.exit(1 if problems else 0)
