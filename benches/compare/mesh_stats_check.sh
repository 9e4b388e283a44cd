#!/usr/bin/env bash
# Cross-checks `rosi3d mesh-stats` against trimesh on the built-in shapes (written as STL, PLY
# and OBJ) and on STL triangulations of the sample CAD files. Makes its own virtualenv.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
venv="$root/target/venv-compare"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q trimesh numpy scipy networkx
cargo build -q --release -p rosi_cli -p rosi_cad --bins --manifest-path "$root/Cargo.toml"
bin="$root/target/release/rosi3d"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
files=()
for s in demonstrator cube torus hood bowl plate-holes; do
  "$bin" shape "$s" --triangles 20000 -o "$work/$s.stl" >/dev/null; files+=("$work/$s.stl")
done
"$bin" shape hood --triangles 5000 -o "$work/hood.ply" >/dev/null; files+=("$work/hood.ply")
"$bin" shape torus --triangles 5000 -o "$work/torus.obj" >/dev/null; files+=("$work/torus.obj")
cad="$root/../shared/data/cad"
if [ -d "$cad" ]; then
  for f in "$cad"/*.{stp,step,STEP,igs,iges}; do
    [ -f "$f" ] || continue
    out="$work/$(basename "$f").stl"
    "$bin" import "$f" -o "$out" >/dev/null 2>&1 && files+=("$out") || echo "import failed: $f"
  done
fi
"$venv/bin/python" "$root/benches/compare/mesh_stats_check.py" "$bin" "${files[@]}"
