"""A 3D run's state.vtu opened with VTK's own XML reader: one VTK_VOXEL a particle of
particles.csv, each a cube of side l0 centred on its particle's reference position, its cell
displacement, rotation and von Mises stress those of particles.csv.
usage: check_vtu_3d.py RUN_DIR [PARTICLES_CSV VTU] (particles.csv and state.vtu of a simulate run;
final_particles.csv and final.vtu of an optimize run)"""
import csv
import sys
from pathlib import Path

from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

run = Path(sys.argv[1])
particles_csv, vtu = (sys.argv[2], sys.argv[3]) if len(sys.argv) > 3 else ("particles.csv", "state.vtu")
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


rows = list(csv.DictReader(open(run / particles_csv)))
reader = vtkXMLUnstructuredGridReader()
reader.SetFileName(str(run / vtu))
reader.Update()
grid = reader.GetOutput()
n = len(rows)
l0 = grid.GetFieldData().GetArray("spacing").GetValue(0)
check(grid.GetNumberOfCells() == n, f"{vtu}: {grid.GetNumberOfCells()} cells, {n} particles of {particles_csv}")
check(all(grid.GetCellType(c) == 11 for c in range(n)), f"{vtu}: every cell a VTK_VOXEL (11)")
worst_centre = worst_side = worst_value = 0.0
cells = grid.GetCellData()
u, rot, vm = cells.GetArray("displacement"), cells.GetArray("rotation"), cells.GetArray("von_mises")
check(rot.GetNumberOfComponents() == 3, f"{vtu}: the rotation has three components")
for c, row in enumerate(rows):
    b = grid.GetCell(c).GetBounds()
    centre = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    ref = [float(row["x0"]), float(row["y0"]), float(row["z0"])]
    worst_centre = max(worst_centre, max(abs(a - r) for a, r in zip(centre, ref)))
    worst_side = max(worst_side, max(abs(b[2 * a + 1] - b[2 * a] - l0) for a in range(3)))
    want = [float(row[k]) for k in ("ux", "uy", "uz", "rotation_x", "rotation_y", "rotation_z", "von_mises")]
    got = list(u.GetTuple3(c)) + list(rot.GetTuple3(c)) + [vm.GetValue(c)]
    worst_value = max(worst_value, max((abs(g - w) / abs(w) for g, w in zip(got, want) if w != 0), default=0.0))
check(worst_centre <= 1e-12 * l0 * 100, f"{vtu}: cells centred on their particles (worst {worst_centre:.3g} m)")
check(worst_side <= 1e-12 * l0 * 100, f"{vtu}: every cell a cube of side l0 (worst {worst_side:.3g} m)")
# particles.csv writes the shortest text that reads back the same double.
check(worst_value == 0.0, f"{vtu}: cell data equal those of {particles_csv} (worst relative {worst_value:.3g})")
sys.exit(1 if failures else 0)
