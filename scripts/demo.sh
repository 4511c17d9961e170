#!/usr/bin/env bash
# Runs `medial validate`, `medial spheres` and `medial view` on the bundled example mesh and
# prints a short summary. Outputs go to demo-output/: the medial points with their sheets
# (PLY), the medial spheres (x y z r and .ma), the boundary of their union (PLY mesh), the
# JSON report and one HTML page showing them (spot_view.html).
set -euo pipefail
build=${1:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
out="$root/demo-output"
mesh="$root/data/spot.obj"
mkdir -p "$out"
"$root/$build/medial" validate "$mesh"
echo
echo "Medial points, sheets and the union of medial spheres at resolution 256 (about 3 s on 2 cores)..."
"$root/$build/medial" spheres "$mesh" --simplify \
  --points "$out/spot_points.ply" -o "$out/spot_spheres.txt" --ma "$out/spot_spheres.ma" \
  --union-mesh "$out/spot_union.ply" --report "$out/spot_report.json"
echo
"$root/$build/medial" view "$mesh" "$out/spot_points.ply" "$out/spot_union.ply" -o "$out/spot_view.html" \
  --from 1,0.35,1
echo
echo "Open $out/spot_view.html in a browser (self-contained: the mesh, the points by sheet,"
echo "a clicked point's spokes, the union; docs/viewer.md), the PLY files in MeshLab, or write .vtp for"
echo "ParaView (medial points MESH -o points.vtp; docs/file-formats.md);"
echo "load the points with numpy (tools/medial_ply.py, docs/file-formats.md)."
