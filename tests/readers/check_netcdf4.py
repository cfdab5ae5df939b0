"""Reads a woven hex mesh with Debian's python3-netcdf4, as plain netCDF (no Exodus library), and
checks it against the surface it was woven from and the `stc weave --json` report:

- the element variable names are sheet_1..3, chord_1..3, scaled_jacobian;
- the info records hold "stc: hexes/sheets/chords N" equal to the file's element count and the
  report's figures, and "stc: wedges formed N", "stc: wedges resolved N", "stc: degree-2 2-cells
  removed N", "stc: surface changed yes|no" equal to the report's wedges_formed,
  wedges_resolved, degree2_removed and surface_changed;
- when the report says the surface did not change: the side set "boundary" has one (element,
  side) per surface quad, and the face of each is that quad, node for node and with the same
  orientation (surface nodes keep their ids);
- the node set "boundary_nodes" is the set of surface vertices;
- the --json report is valid JSON (json.load) with status STC_OK.

usage: /usr/bin/python3 check_netcdf4.py MESH.exo SURFACE.obj WEAVE.json"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exodus_common import HEX8_SIDES, fail, read_obj, same_cycle, skip  # noqa: E402

try:
    import netCDF4
except ImportError as e:
    skip("netCDF4 is not installed for %s (Debian package python3-netcdf4): %s" % (sys.executable, e))

path, surface, report_path = sys.argv[1:4]
with open(report_path) as f:
    try:
        report = json.load(f)
    except ValueError as e:
        fail("%s: stc weave --json printed invalid JSON: %s" % (report_path, e))
if report.get("status") != "STC_OK":
    fail("%s: status %r" % (report_path, report.get("status")))


def strings(ds, name):
    var = ds.variables[name]
    var.set_auto_chartostring(False)
    return [b"".join(row).decode().rstrip("\0").rstrip() for row in var[:].filled(b"")]


ds = netCDF4.Dataset(path)
num_elem = ds.dimensions["num_elem"].size

names = strings(ds, "name_elem_var")
expected = ["sheet_1", "sheet_2", "sheet_3", "chord_1", "chord_2", "chord_3", "scaled_jacobian"]
if names != expected:
    fail("%s: element variables %s, expected %s" % (path, names, expected))

info = strings(ds, "info_records")
facts = {}
for line in info:
    if line.startswith("stc: "):
        key, _, value = line[5:].rpartition(" ")
        if key in facts:
            fail("%s: info record '%s' appears twice" % (path, key))
        facts[key] = value
want = {
    "hexes": str(num_elem),
    "sheets": str(report["sheets"]),
    "chords": str(report["chords"]),
    "wedges formed": str(report["wedges_formed"]),
    "wedges resolved": str(report["wedges_resolved"]),
    "degree-2 2-cells removed": str(report["degree2_removed"]),
    "surface changed": "yes" if report["surface_changed"] else "no",
}
if str(report["hexes"]) != str(num_elem):
    fail("%s: %d elements but the report says %s hexes" % (path, num_elem, report["hexes"]))
for key, value in want.items():
    if facts.get(key) != value:
        fail("%s: info record 'stc: %s' is %r, expected %r (records: %s)" % (path, key, facts.get(key), value, info))

if ds.dimensions["num_side_sets"].size != 1:
    fail("%s: %d side sets, expected 1 (one closed surface)" % (path, ds.dimensions["num_side_sets"].size))
if strings(ds, "ss_names") != ["boundary"]:
    fail("%s: side set names %s, expected ['boundary']" % (path, strings(ds, "ss_names")))
elems = [int(e) for e in ds.variables["elem_ss1"][:]]
sides = [int(s) for s in ds.variables["side_ss1"][:]]
verts, quads = read_obj(surface)
node_set = sorted(int(n) - 1 for n in ds.variables["node_ns1"][:])


def check_boundary_is_surface():
    if len(elems) != len(quads):
        fail("%s: the side set has %d faces, the surface %d quads" % (path, len(elems), len(quads)))

    conn = []  # element e (0-based, in block order) -> its 8 nodes, 0-based
    block = 1
    while "connect%d" % block in ds.variables:
        conn.extend([int(n) - 1 for n in row] for row in ds.variables["connect%d" % block][:])
        block += 1
    if len(conn) != num_elem:
        fail("%s: the blocks hold %d elements, num_elem is %d" % (path, len(conn), num_elem))
    if "coordx" in ds.variables:
        xyz = list(zip(*(ds.variables["coord" + c][:].tolist() for c in "xyz")))
    else:
        xyz = list(zip(*ds.variables["coord"][:].tolist()))

    by_nodes = {frozenset(q): q for q in quads}
    matched = set()
    for i, (e, s) in enumerate(zip(elems, sides)):
        if not (1 <= e <= num_elem and 1 <= s <= 6):
            fail("%s: side set entry %d is element %d side %d" % (path, i + 1, e, s))
        face = [conn[e - 1][c] for c in HEX8_SIDES[s - 1]]
        quad = by_nodes.get(frozenset(face))
        if quad is None:
            fail("%s: side set entry %d (element %d side %d, nodes %s) is no surface quad"
                 % (path, i + 1, e, s, [n + 1 for n in face]))
        if not same_cycle(face, quad):
            fail("%s: side set entry %d (element %d side %d) runs %s, the surface quad %s"
                 % (path, i + 1, e, s, [n + 1 for n in face], [n + 1 for n in quad]))
        for n in face:
            if any(abs(a - b) > 1e-12 for a, b in zip(xyz[n], verts[n])):
                fail("%s: node %d is at %s, the surface vertex at %s" % (path, n + 1, xyz[n], verts[n]))
        matched.add(quad)
    if len(matched) != len(quads):
        fail("%s: the side set covers %d of the %d surface quads" % (path, len(matched), len(quads)))

    if node_set != sorted({n for q in quads for n in q}):
        fail("%s: the node set is not the set of the %d surface vertices" % (path, len(verts)))


if report["surface_changed"]:
    print("note: the report says wedge resolution changed the surface: the side set is not "
          "compared with %s" % surface)
else:
    check_boundary_is_surface()
print("ok: %s: %d elements, variables %s, %d 'stc:' info records, side set of %d faces%s, node set "
      "of %d nodes" % (path, num_elem, ", ".join(names), len(facts), len(elems),
                       "" if report["surface_changed"] else " = the surface", len(node_set)))
