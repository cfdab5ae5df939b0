#!/usr/bin/env python3
# Survey of the shared surfaces: `stc weave --json` on each, one line per surface and the totals
# (statuses, valid meshes, bounded by the input surface, inverted hexes, failure messages).
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--stc", default=os.path.join(here, "..", "build", "bin", "stc"))
    ap.add_argument("--shared", default=os.path.join(here, "..", "..", "shared"))
    ap.add_argument("--set", default="plantri,gmsh", help="plantri, gmsh or both")
    ap.add_argument("--max-seconds", help="wall-clock limit per surface (0: none; default 30 "
                    "unless --max-cpu-seconds is given)")
    ap.add_argument("--max-cpu-seconds", help="CPU-time limit per surface (stc weave "
                    "--max-cpu-seconds): unlike the wall-clock one, the same on a loaded machine")
    ap.add_argument("--json-out", help="write every report as one JSON list here")
    ap.add_argument("extra", nargs="*", help="stc weave flags passed through (after --)")
    a = ap.parse_args()
    files = []
    if "plantri" in a.set:
        files += sorted(glob.glob(os.path.join(a.shared, "surfaces", "plantri", "c3_*.obj")))
    if "gmsh" in a.set:
        files += sorted(glob.glob(os.path.join(a.shared, "surfaces", "gmsh", "*.obj")))
    rows = []
    tmp = tempfile.mkdtemp(prefix="stc-survey-")
    print(f"{'surface':22} {'status':26} {'hexes':>6} {'wedges':>6} {'valid':>5} {'same surf':>9} "
          f"{'inverted':>8} {'min sj':>7} {'seconds':>7}")
    for f in files:
        name = os.path.splitext(os.path.basename(f))[0]
        out = os.path.join(tmp, name + ".exo")
        wall = a.max_seconds if a.max_seconds is not None else ("0" if a.max_cpu_seconds else "30")
        cmd = [a.stc, "weave", f, "-o", out, "--force", "--json", "--max-seconds", wall]
        if a.max_cpu_seconds is not None:
            cmd += ["--max-cpu-seconds", a.max_cpu_seconds]
        cmd += a.extra
        p = subprocess.run(cmd, capture_output=True, text=True)
        try:
            j = json.loads(p.stdout)
        except ValueError:
            j = {"status": f"exit {p.returncode}", "error": p.stderr.strip()[-300:]}
        j["surface_name"] = name
        rows.append(j)
        valid = bool(j.get("mesh_valid"))
        same = valid and not j.get("surface_changed")
        msj = j.get("min_scaled_jacobian")
        print(f"{name:22} {str(j.get('status')):26} {j.get('hexes', '-')!s:>6} "
              f"{j.get('wedges_formed', '-')!s:>6} {'yes' if valid else 'no':>5} "
              f"{'yes' if same else 'no':>9} {j.get('inverted_hexes', '-')!s:>8} "
              f"{(f'{msj:.3f}' if isinstance(msj, (int, float)) else '-'):>7} "
              f"{j.get('weave_seconds', 0):7.2f}")
        if os.path.exists(out):
            os.remove(out)
    os.rmdir(tmp)
    n = len(rows)
    statuses = {}
    for r in rows:
        statuses[str(r.get("status"))] = statuses.get(str(r.get("status")), 0) + 1
    valid = [r for r in rows if r.get("mesh_valid")]
    same = [r for r in valid if not r.get("surface_changed")]
    untangled = [r for r in valid if r.get("inverted_hexes") == 0]
    print(f"\n{n} surfaces: {len(valid)} valid meshes "
          f"({len(same)} bounded by the input surface, {len(valid) - len(same)} by a modified one), "
          f"{len(untangled)} with no inverted hex")
    print("statuses: " + ", ".join(f"{k} {v}" for k, v in sorted(statuses.items())))
    # Issue 5 asks to check the paper's claim that wedges from weaving always give case 1
    # (a loop split) when they reach the surface: the surface events of the valid meshes.
    cases = {"split": 0, "keep": 0, "splice": 0}
    for r in valid:
        for k, v in r.get("resolution", {}).get("loop_cases", {}).items():
            cases[k] = cases.get(k, 0) + v
    res = [r.get("resolution", {}) for r in valid]
    print(f"surface events of the valid meshes: case 1 (split) {cases['split']}, case 2 (keep) "
          f"{cases['keep']}, case 3 (splice) {cases['splice']}; wedges collapsed "
          f"{sum(x.get('wedges_collapsed', 0) for x in res)}, driven "
          f"{sum(x.get('wedges_driven', 0) for x in res)}, met "
          f"{sum(x.get('wedges_met', 0) for x in res)}; degree-2 2-cells formed "
          f"{sum(x.get('degree2_formed', 0) for x in res)}, removed "
          f"{sum(x.get('degree2_removed', 0) for x in res)}; inverted hexes "
          f"{sum(r.get('inverted_hexes', 0) for r in valid)}")
    for r in rows:
        if r.get("message"):
            print(f"  {r['surface_name']}: {r['message'][:160]}")
    if a.json_out:
        with open(a.json_out, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
