"""Reads a woven hex mesh with meshio (Debian's python3-meshio) and checks what a meshio user
sees: HEXES hexahedra and nothing else, the element variables as cell data, and scaled_jacobian
equal to the scaled Jacobian recomputed here from meshio's points and cells, all of them 1.0
within 1e-9 for a mesh of cubes.

usage: /usr/bin/python3 check_meshio.py MESH.exo HEXES"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exodus_common import fail, scaled_jacobian, skip  # noqa: E402

try:
    import meshio
except ImportError as e:
    skip("meshio is not installed for %s (Debian package python3-meshio): %s" % (sys.executable, e))

path, hexes = sys.argv[1], int(sys.argv[2])
mesh = meshio.read(path)
types = sorted({c.type for c in mesh.cells})
if types != ["hexahedron"]:
    fail("%s: meshio sees cell types %s, expected only hexahedron" % (path, types))
cells = [row for c in mesh.cells for row in c.data.tolist()]
if len(cells) != hexes:
    fail("%s: meshio sees %d hexahedra, expected %d" % (path, len(cells), hexes))

expected_vars = ["sheet_1", "sheet_2", "sheet_3", "chord_1", "chord_2", "chord_3", "scaled_jacobian"]
missing = [v for v in expected_vars if v not in mesh.cell_data]
if missing:
    fail("%s: cell data %s lacks %s" % (path, sorted(mesh.cell_data), missing))
sj = [float(x) for block in mesh.cell_data["scaled_jacobian"] for x in block]
if len(sj) != hexes:
    fail("%s: scaled_jacobian has %d values for %d hexahedra" % (path, len(sj), hexes))

points = mesh.points.tolist()
for i, (row, value) in enumerate(zip(cells, sj)):
    mine = scaled_jacobian([points[n] for n in row])
    if abs(mine - value) > 1e-9:
        fail("%s: hex %d: scaled_jacobian %.17g in the file, %.17g recomputed" % (path, i + 1, value, mine))
    if abs(value - 1.0) > 1e-9:
        fail("%s: hex %d: scaled_jacobian %.17g, expected 1.0 within 1e-9" % (path, i + 1, value))
for name in expected_vars[:6]:
    values = [float(x) for block in mesh.cell_data[name] for x in block]
    if len(values) != hexes or min(values) < 1 or any(v != int(v) for v in values):
        fail("%s: %s is not one 1-based id per hexahedron" % (path, name))
print("ok: %s: %d hexahedra, %d cell data arrays, scaled_jacobian min %.17g max %.17g"
      % (path, len(cells), len(mesh.cell_data), min(sj), max(sj)))
