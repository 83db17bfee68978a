"""The result files of an `mpstopo optimize` run, opened with readers mpstopo did not write:
VTK's XML reader for the .vtu files, ezdxf for the DXF outline, an XML parser for the SVG, and
a plain reading of the binary STL. Usage: check_outputs.py RUN_DIR [SMOOTH_DXF]
Prints what it checked and exits 1 on the first failure."""
import csv
import json
import math
import struct
import sys
import xml.etree.ElementTree as ET
from collections import Counter, defaultdict
from pathlib import Path

from vtkmodules.vtkFiltersVerdict import vtkCellSizeFilter
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
import ezdxf

run = Path(sys.argv[1])
failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures += 1


def close(a, b, rel):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


summary = json.loads((run / "summary.json").read_text())
l0, t = summary["spacing"], summary["thickness"]
rows = list(csv.DictReader(open(run / "final_particles.csv")))
n = len(rows)
for key in ("version", "units", "phase_seconds"):
    check(key in summary, f"summary.json has {key}")
check(set(summary["phase_seconds"]) == {"setup", "stages", "stage_files", "checkpoints", "final_files"},
      "summary.json: the phases")

# ---- VTU: cells, their area, the arrays.
def read_vtu(path):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


grid = read_vtu(run / "final.vtu")
check(grid.GetNumberOfCells() == n, f"final.vtu: {grid.GetNumberOfCells()} cells, {n} particles")
check(all(grid.GetCellType(c) == 8 for c in range(n)), "final.vtu: every cell a VTK_PIXEL (8)")
sizes = vtkCellSizeFilter()
sizes.SetInputData(grid)
sizes.Update()
area = sizes.GetOutput().GetCellData().GetArray("Area")
total = sum(area.GetValue(c) for c in range(n))
# Each cell's area is l0^2 computed from four corners of the lattice: exact to a few ulps.
check(close(total, n * l0 * l0, 1e-12), f"final.vtu: total cell area {total!r} = n l0^2 = {n * l0 * l0!r}")
check(close(grid.GetFieldData().GetArray("spacing").GetValue(0), l0, 0), "final.vtu: field data spacing = l0")
cd = grid.GetCellData()
names = {cd.GetArrayName(k) for k in range(cd.GetNumberOfArrays())}
check(names == {"displacement", "rotation", "von_mises", "hydrostatic", "role", "birth_stage"},
      f"final.vtu: cell arrays {sorted(names)}")
u, vm = cd.GetArray("displacement"), cd.GetArray("von_mises")
worst = 0.0
for c, row in enumerate(rows):
    # The CSV writes the shortest text that reads back to the same double: the arrays agree exactly.
    worst = max(worst, abs(u.GetComponent(c, 0) - float(row["ux"])), abs(u.GetComponent(c, 1) - float(row["uy"])),
                abs(vm.GetValue(c) - float(row["von_mises"])))
check(worst == 0.0, f"final.vtu: displacement and von Mises equal final_particles.csv's (worst difference {worst})")
pts = grid.GetPoints()
centre_ok = True
for c, row in enumerate(rows):
    cell = grid.GetCell(c)
    xs = [pts.GetPoint(cell.GetPointId(k))[0] for k in range(4)]
    ys = [pts.GetPoint(cell.GetPointId(k))[1] for k in range(4)]
    centre_ok &= close(sum(xs) / 4, float(row["x0"]), 1e-12) and close(sum(ys) / 4 + 1e-300, float(row["y0"]) + 1e-300, 1e-12)
check(centre_ok, "final.vtu: each cell centred on its particle's reference position")
# Point displacement: the mean of the cells at the corner.
at = defaultdict(list)
for c in range(n):
    cell = grid.GetCell(c)
    for k in range(4):
        at[cell.GetPointId(k)].append(c)
pu = grid.GetPointData().GetArray("displacement")
worst = max(abs(pu.GetComponent(p, d) - sum(u.GetComponent(c, d) for c in cs) / len(cs))
            for p, cs in at.items() for d in (0, 1))
scale = max(abs(u.GetComponent(c, d)) for c in range(n) for d in (0, 1))
check(worst <= 1e-12 * scale, f"final.vtu: point displacement = mean of the corner's cells (worst {worst:.3g})")
roles = Counter(int(cd.GetArray("role").GetValue(c)) for c in range(n))
births = [int(cd.GetArray("birth_stage").GetValue(c)) for c in range(n)]
check(set(roles) <= {0, 1, 2, 3}, f"final.vtu: roles {dict(roles)}")
check(min(births) >= 0 and max(births) <= summary["stages"], f"final.vtu: birth stages in [0, {summary['stages']}]")
expect_roles = json.loads(sys.argv[3]) if len(sys.argv) > 3 else None
if expect_roles:
    got = {k: roles.get(int(k), 0) for k in expect_roles}
    check(got == expect_roles, f"final.vtu: role counts {got} = {expect_roles}")
for stage_file in sorted(run.glob("stage_*.vtu")):
    g = read_vtu(stage_file)
    check(g.GetNumberOfCells() > 0 and g.GetCellData().GetArray("von_mises") is not None, f"{stage_file.name} opens")


# ---- The outline: SVG and DXF enclose the cells' area; the STL solid their volume.
def shoelace(points):
    return 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(points, points[1:] + points[:1]))


def dxf_loops(path):
    doc = ezdxf.readfile(str(path))
    loops, entities = [], list(doc.modelspace())
    check(all(e.dxftype() == "POLYLINE" and e.is_closed for e in entities),
          f"{path.name}: {len(entities)} entities, each a closed POLYLINE")
    for e in entities:
        loops.append((e.dxf.layer, [(v.dxf.location[0], v.dxf.location[1]) for v in e.vertices]))
    return loops


loops = dxf_loops(run / "design.dxf")
signed = sum(shoelace(p) for _, p in loops)
check(close(signed, n * l0 * l0, 1e-9), f"design.dxf: signed area of the loops {signed!r} = n l0^2")
check(all((shoelace(p) < 0) == (layer == "HOLES") for layer, p in loops), "design.dxf: holes (clockwise) on HOLES")
pieces = sum(layer == "OUTLINE" for layer, _ in loops)
holes = len(loops) - pieces
check((pieces == 1) == summary["connected"], f"design.dxf: {pieces} outer loop(s), {holes} hole(s), connected: {summary['connected']}")

svg = ET.parse(run / "design.svg").getroot()
path = svg.find("{http://www.w3.org/2000/svg}path").get("d").split()
svg_loops, current = [], []
for token in path:
    if token == "Z":
        svg_loops.append(current)
        current = []
        continue
    x, y = token[1:].split(",")
    current.append((float(x), -float(y)))
svg_area = sum(shoelace(p) for p in svg_loops)
check(close(svg_area, n * (1000 * l0) ** 2, 1e-9), f"design.svg: area {svg_area!r} mm^2 = n (1000 l0)^2")
check(svg.get("width").endswith("mm"), "design.svg: sized in millimetres")

data = (run / "design.stl").read_bytes()
count = struct.unpack_from("<I", data, 80)[0]
check(len(data) == 84 + 50 * count, f"design.stl: {count} triangles, {len(data)} bytes")
volume, edges, normals_ok = 0.0, Counter(), True
for k in range(count):
    f = struct.unpack_from("<12f", data, 84 + 50 * k)
    nrm, a, b, c = f[0:3], f[3:6], f[6:9], f[9:12]
    # Divergence theorem: the signed volumes of the tetrahedra from the origin.
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6
    e1 = [b[i] - a[i] for i in range(3)]
    e2 = [c[i] - a[i] for i in range(3)]
    cross = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0])
    normals_ok &= sum(cross[i] * nrm[i] for i in range(3)) > 0
    for p, q in ((a, b), (b, c), (c, a)):
        edges[(p, q)] += 1
check(normals_ok, "design.stl: every normal points the way its vertices wind (outward)")
# Closed and consistently oriented: every directed edge is matched by its reverse.
unmatched = sum(1 for (p, q), m in edges.items() if edges.get((q, p), 0) != m)
check(unmatched == 0, f"design.stl: every edge is met by its reverse ({unmatched} unmatched)")
# float32 coordinates: the volume to about 1e-6.
check(close(volume, n * l0 * l0 * t, 1e-5), f"design.stl: volume {volume:.9g} = n l0^2 t = {n * l0 * l0 * t:.9g}")

if len(sys.argv) > 2 and sys.argv[2] != "-":
    smooth = dxf_loops(Path(sys.argv[2]))
    sp = sum(layer == "OUTLINE" for layer, _ in smooth)
    sh = len(smooth) - sp
    s_area = sum(shoelace(p) for _, p in smooth)
    # Smoothing cuts an eighth of a cell off every convex corner and adds one at every concave one.
    want = (n + (sh - sp) / 2) * l0 * l0
    check(close(s_area, want, 1e-9), f"smoothed DXF: area {s_area!r} = (n + (holes - pieces) / 2) l0^2 = {want!r}")
    check(sum(len(p) for _, p in smooth) < sum(len(p) for _, p in loops) * 4, "smoothed DXF: vertices")

# ---- The stage series: stages.pvd lists every stage file in the folder, in stage order, each one
# VTK reads.
series = ET.parse(run / "stages.pvd").getroot()
check(series.tag == "VTKFile" and series.get("type") == "Collection", "stages.pvd: a VTK collection")
listed = [(int(d.get("timestep")), d.get("file")) for d in series.iter("DataSet")]
on_disk = sorted(f.name for f in run.glob("stage_*.vtu"))
check(sorted(f for _, f in listed) == on_disk and len(listed) >= 2,
      f"stages.pvd: its {len(listed)} files are the folder's stage files")
check([s for s, _ in listed] == sorted(s for s, _ in listed) and all(f == f"stage_{s:04d}.vtu" for s, f in listed),
      "stages.pvd: timesteps in order, each naming its stage's file")
check(all(read_vtu(run / f).GetNumberOfCells() > 0 for _, f in listed), "stages.pvd: every listed file opens in VTK")

# ---- Figures: each format's own header, the pictures' content as VTK's PNG reader decodes them,
# and the animation's chunks as the APNG specification has them.
def colour_content(path):
    """The fraction of a picture's pixels that are coloured (not white, grey or black), and how
    many different colours they have: a blank or grey canvas has none."""
    reader = vtkPNGReader()
    reader.SetFileName(str(path))
    reader.Update()
    scalars = reader.GetOutput().GetPointData().GetScalars()
    pixels, coloured, colours = scalars.GetNumberOfTuples(), 0, set()
    for k in range(pixels):
        v = scalars.GetTuple(k)[:3]
        if max(v) - min(v) > 8:
            coloured += 1
            colours.add(v)
    return coloured / pixels, len(colours)


# The design's cells are coloured by von Mises stress (a third of the picture at mass ratio 0.5
# on the 80 x 50 cantilever), the history's two curves a percent of its pixels.
for name, least_fraction, least_colours in (("topology", 0.05, 20), ("deformed", 0.05, 20), ("relative_std", 0.002, 2)):
    check((run / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{name}.png is a PNG")
    fraction, colours = colour_content(run / f"{name}.png")
    check(fraction >= least_fraction and colours >= least_colours,
          f"{name}.png: {100 * fraction:.1f} % of its pixels coloured, {colours} colours")
    if (run / f"{name}.svg").exists():
        root = ET.parse(run / f"{name}.svg").getroot()
        check(root.tag == "{http://www.w3.org/2000/svg}svg", f"{name}.svg is an SVG document")
    if (run / f"{name}.pdf").exists():
        pdf = (run / f"{name}.pdf").read_bytes()
        check(pdf.startswith(b"%PDF-") and b"%%EOF" in pdf[-32:], f"{name}.pdf is a whole PDF")

frames = sorted(run.glob("topology_stage_*.png"))
if len(frames) >= 2:
    import zlib
    data = (run / "evolution.png").read_bytes()
    at, chunks = 8, []
    while at < len(data):
        length = struct.unpack_from(">I", data, at)[0]
        kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + length]
        crc_ok = struct.unpack_from(">I", data, at + 8 + length)[0] == zlib.crc32(kind + body)
        chunks.append((kind, body, crc_ok))
        at += 12 + length
    kinds = [k for k, _, _ in chunks]
    check(all(ok for _, _, ok in chunks), f"evolution.png: every chunk's CRC ({len(chunks)} chunks)")
    check(kinds[0] == b"IHDR" and kinds[1] == b"acTL" and kinds[-1] == b"IEND", "evolution.png: IHDR, acTL ... IEND")
    num_frames = struct.unpack_from(">I", chunks[1][1], 0)[0]
    check(num_frames == len(frames) == kinds.count(b"fcTL"),
          f"evolution.png: {num_frames} frames, {len(frames)} stage pictures, {kinds.count(b'fcTL')} fcTL")
    sequence = [struct.unpack_from(">I", b, 0)[0] for k, b, _ in chunks if k in (b"fcTL", b"fdAT")]
    check(sequence == list(range(len(sequence))), "evolution.png: fcTL and fdAT sequence numbers 0, 1, 2, ...")

print(f"{failures} failure(s)")
sys.exit(1 if failures else 0)
