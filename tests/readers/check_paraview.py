"""Reads a woven hex mesh with ParaView's Exodus II reader (Debian's paraview, run as
`xvfb-run -a pvpython check_paraview.py MESH.exo HEXES`) and checks what a ParaView user sees:
HEXES cells, the element variable scaled_jacobian offered and loaded as cell data, with values
1.0 within 1e-9 for a mesh of cubes, and the side set "boundary"."""
import sys

try:
    from paraview.simple import ExodusIIReader
except ImportError as e:
    print("SKIP: paraview.simple cannot be imported by %s: %s" % (sys.executable, e))
    sys.exit(77)


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


path, hexes = sys.argv[1], int(sys.argv[2])
reader = ExodusIIReader(FileName=[path])
available = list(reader.ElementVariables.Available)
if "scaled_jacobian" not in available:
    fail("%s: ParaView offers element variables %s, without scaled_jacobian" % (path, available))
reader.ElementVariables = ["scaled_jacobian"]
reader.UpdatePipeline()
cells = reader.GetDataInformation().GetNumberOfCells()
if cells != hexes:
    fail("%s: ParaView reads %d cells, expected %d" % (path, cells, hexes))
if "scaled_jacobian" not in reader.CellData.keys():
    fail("%s: scaled_jacobian is not loaded as cell data (%s)" % (path, reader.CellData.keys()))
lo, hi = reader.CellData["scaled_jacobian"].GetRange()
if abs(lo - 1.0) > 1e-9 or abs(hi - 1.0) > 1e-9:
    fail("%s: scaled_jacobian ranges over [%.17g, %.17g], expected 1.0 within 1e-9" % (path, lo, hi))
side_sets = list(reader.SideSetArrayStatus.Available)
if side_sets != ["boundary"]:
    fail("%s: ParaView lists side sets %s, expected ['boundary']" % (path, side_sets))
print("ok: %s: ParaView reads %d cells, scaled_jacobian in [%.17g, %.17g], side sets %s"
      % (path, cells, lo, hi, side_sets))
