"""A run across MPI ranks' state.pvtu opened with VTK's own parallel reader, against the state.vtu
of the single-process engine's run of the same scene: one piece a rank, each cell of the engine's
grid once among the pieces, with its role and (to `limit` of the largest) its displacement; and
every corner of every piece with the engine's corner displacement there, also where pieces meet (a
corner's mean is over the cells of every piece).
usage: check_pvtu.py ENGINE_RUN_DIR RANKS_RUN_DIR RANKS [LIMIT]"""
import sys
from pathlib import Path

from vtkmodules.vtkIOXML import vtkXMLPUnstructuredGridReader, vtkXMLUnstructuredGridReader

engine_dir, ranks_dir, ranks = Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3])
limit = float(sys.argv[4]) if len(sys.argv) > 4 else 1e-5
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def read(reader, path):
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


engine = read(vtkXMLUnstructuredGridReader(), engine_dir / "state.vtu")
parallel_reader = vtkXMLPUnstructuredGridReader()
parallel = read(parallel_reader, ranks_dir / "state.pvtu")
check(parallel_reader.GetNumberOfPieces() == ranks, f"state.pvtu: {parallel_reader.GetNumberOfPieces()} pieces, {ranks} ranks")
for r in range(ranks):
    check((ranks_dir / ("state_%04d.vtu" % r)).is_file(), f"state_{r:04d}.vtu written")
l0 = engine.GetFieldData().GetArray("spacing").GetValue(0)


def key(x):  # a position on the lattice's grid of corners and centres, in half cells
    return tuple(round(2 * c / l0) for c in x)


def centre(grid, c):
    b = grid.GetCell(c).GetBounds()
    return key(((b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2))


def cells(grid):
    u, role = grid.GetCellData().GetArray("displacement"), grid.GetCellData().GetArray("role")
    return {centre(grid, c): (u.GetTuple3(c), role.GetValue(c)) for c in range(grid.GetNumberOfCells())}


want, got = cells(engine), cells(parallel)
check(parallel.GetNumberOfCells() == engine.GetNumberOfCells(),
      f"{parallel.GetNumberOfCells()} cells among the pieces, {engine.GetNumberOfCells()} in the engine's grid")
check(set(got) == set(want), "the pieces' cells are the engine's cells")
largest = max(max(abs(a) for a in u) for u, _ in want.values())
worst = max((max(abs(a - b) for a, b in zip(got[k][0], want[k][0])) for k in want if k in got), default=0.0)
check(worst <= limit * largest, f"cell displacements within {limit:g} of the largest ({worst / largest:.3g})")
check(all(got[k][1] == want[k][1] for k in want if k in got), "every cell's role the engine's")
engine_points = engine.GetPoints()
engine_u = engine.GetPointData().GetArray("displacement")
at = {key(engine_points.GetPoint(p)): engine_u.GetTuple3(p) for p in range(engine.GetNumberOfPoints())}
points, point_u = parallel.GetPoints(), parallel.GetPointData().GetArray("displacement")
worst = 0.0
for p in range(parallel.GetNumberOfPoints()):
    k = key(points.GetPoint(p))
    if k not in at:
        check(False, f"a piece's corner at {points.GetPoint(p)} is no corner of the engine's grid")
        break
    worst = max(worst, max(abs(a - b) for a, b in zip(point_u.GetTuple3(p), at[k])))
check(worst <= limit * largest, f"corner displacements of every piece within {limit:g} of the largest ({worst / largest:.3g})")
sys.exit(1 if failures else 0)
