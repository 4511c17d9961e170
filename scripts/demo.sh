#!/usr/bin/env bash
# Runs `medial validate` and `medial points` on the bundled example mesh and prints a
# short summary. Outputs go to demo-output/ (points PLY, JSON report).
set -euo pipefail
build=${1:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
out="$root/demo-output"
mesh="$root/data/spot.obj"
mkdir -p "$out"
"$root/$build/medial" validate "$mesh"
echo
echo "Computing medial points at resolution 256 (about a minute on 2 cores; a progress line shows on a terminal)..."
"$root/$build/medial" points "$mesh" -o "$out/spot_points.ply" --report "$out/spot_report.json"
echo
echo "Open $out/spot_points.ply in MeshLab or ParaView, or load it with numpy (docs/file-formats.md)."
