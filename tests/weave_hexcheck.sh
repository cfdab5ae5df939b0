#!/bin/sh
# Weaves every shared plantri c3_* surface with `stc weave --json`, and for every mesh written runs
# the independent checker ../shared/tools/hexcheck.py on it (against the input surface, or the
# modified surface when wedge resolution changed it) and compares its verdict and minimum scaled
# Jacobian with `stc check`'s. Prints one line per surface and the totals; fails on any
# disagreement (not on surfaces that do not weave: tests/test_weave_surfaces.cpp lists those).
# usage: weave_hexcheck.sh STC_CLI SHARED_DIR WORK_DIR
stc=$1; shared=$2; work=$3
mkdir -p "$work" || exit 1
total=0; written=0; agree=0; disagree=0; bounded=0
for f in "$shared"/surfaces/plantri/c3_*.obj; do
  b=$(basename "$f" .obj)
  total=$((total + 1))
  rm -f "$work/$b.exo" "$work/$b.surface.obj"
  "$stc" weave "$f" -o "$work/$b.exo" --force --json --max-seconds 60 \
    --surface-out "$work/$b.surface.obj" > "$work/$b.json" 2> "$work/$b.err"
  if [ ! -e "$work/$b.exo" ]; then
    echo "$b: not woven: $(head -c 160 "$work/$b.err")"
    continue
  fi
  written=$((written + 1))
  /usr/bin/python3 - "$work/$b.json" "$work/$b.exo" "$f" "$work/$b.surface.obj" "$shared/tools/hexcheck.py" <<'PY'
import json, subprocess, sys
js, exo, surf, mod, hexcheck = sys.argv[1:6]
d = json.load(open(js))
against = mod if d["surface_changed"] else surf
out = subprocess.run(["/usr/bin/python3", hexcheck, exo, against, "--json"], capture_output=True, text=True)
h = json.loads(out.stdout)
same = (h["valid"] == d["mesh_valid"] and abs(h["min_scaled_jacobian"] - d["min_scaled_jacobian"]) < 1e-6
        and h["inverted_hexes"] == d["inverted_hexes"])
print("%s: hexes %d wedges %d surface %s | stc check valid %s min SJ %.3f inverted %d | hexcheck valid %s min SJ %.3f inverted %d | %s"
      % (exo.rsplit("/", 1)[-1], d["hexes"], d["wedges_formed"], "changed" if d["surface_changed"] else "input",
         d["mesh_valid"], d["min_scaled_jacobian"], d["inverted_hexes"], h["valid"], h["min_scaled_jacobian"],
         h["inverted_hexes"], "agree" if same else "DISAGREE " + "; ".join(h.get("errors", [])[:2])))
sys.exit(0 if same else 3)
PY
  rc=$?
  if [ $rc -eq 0 ]; then agree=$((agree + 1)); else disagree=$((disagree + 1)); fi
  if [ $rc -eq 0 ] && grep -q '"surface_changed": false' "$work/$b.json" && grep -q '"mesh_valid": true' "$work/$b.json"; then
    bounded=$((bounded + 1))
  fi
done
echo "plantri c3: $total surfaces, $written meshes written, $bounded valid and bounded by the input surface; hexcheck.py agrees with stc check on $agree, disagrees on $disagree"
[ $disagree -eq 0 ] && [ $written -gt 0 ]
