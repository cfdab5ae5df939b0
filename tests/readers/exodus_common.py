"""Helpers shared by the reader checks: the Exodus HEX8 side table, the scaled Jacobian computed
independently of stc (the definition in stc/geom/quality.h and ../shared/tools/hexcheck.py), an
OBJ reader, and the skip convention (exit 77, which ctest maps to "skipped")."""
import math
import sys

SKIP = 77

# Exodus HEX8 sides 1..6 as 0-based corners, counterclockwise seen from outside the hex.
HEX8_SIDES = ((0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (0, 4, 7, 3), (0, 3, 2, 1), (4, 5, 6, 7))
# Corner c's three edge neighbours, ordered so that the frame is right-handed in a positive hex.
HEX8_CORNER_NEIGHBOURS = ((1, 3, 4), (2, 0, 5), (3, 1, 6), (0, 2, 7),
                          (7, 5, 0), (4, 6, 1), (5, 7, 2), (6, 4, 3))


def skip(message):
    print("SKIP: " + message)
    sys.exit(SKIP)


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def scaled_jacobian(points):
    """Minimum over the 8 corners of det(e1 e2 e3) / (|e1| |e2| |e3|); -1 for a zero-length edge."""
    worst = 1.0
    for c, (a, b, d) in enumerate(HEX8_CORNER_NEIGHBOURS):
        p = points[c]
        e = [[points[n][k] - p[k] for k in range(3)] for n in (a, b, d)]
        lengths = [math.sqrt(sum(x * x for x in v)) for v in e]
        if min(lengths) == 0.0:
            return -1.0
        det = (e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1])
               - e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0])
               + e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]))
        worst = min(worst, det / (lengths[0] * lengths[1] * lengths[2]))
    return worst


def read_obj(path):
    """Vertices (xyz) and quads (0-based) of an OBJ file of 'v' and 'f' lines."""
    verts, quads = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append(tuple(float(x) for x in parts[1:4]))
            elif parts[0] == "f":
                quads.append(tuple(int(x.split("/")[0]) - 1 for x in parts[1:]))
    return verts, quads


def same_cycle(a, b):
    """True when b is a rotation of a (same orientation)."""
    a, b = list(a), list(b)
    return len(a) == len(b) and any(a[i:] + a[:i] == b for i in range(len(a)))
