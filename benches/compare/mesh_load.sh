#!/usr/bin/env bash
# Compare loading a 1M-triangle binary STL: RoSi3D (read + weld + Topology::build) against
# trimesh (trimesh.load(process=True), which merges vertices, + face_adjacency), in one run on
# the same file. Creates its own virtualenv with trimesh and numpy.
#
# Usage: benches/compare/mesh_load.sh [RUNS] [TRIANGLES]   (defaults: 5 runs, 1000000 triangles)
# Environment: VENV (default target/compare-venv), CARGO_TARGET_DIR as usual.
set -euo pipefail

RUNS=${1:-5}
TRIANGLES=${2:-1000000}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
VENV=${VENV:-$ROOT/target/compare-venv}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

if [ ! -x "$VENV/bin/python" ]; then
    echo "== creating virtualenv $VENV" >&2
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -c "import trimesh, numpy" 2>/dev/null || {
    echo "== installing trimesh and numpy" >&2
    "$VENV/bin/pip" install --quiet --disable-pip-version-check trimesh numpy
}

echo "== building the RoSi3D timing example (release)" >&2
(cd "$ROOT" && cargo build --quiet --release -p rosi_bench --example load_stl)
BIN=$TARGET/release/examples/load_stl

STL=$WORK/torus.stl
"$BIN" generate "$STL" "$TRIANGLES" >/dev/null
echo "== $(stat -c %s "$STL") bytes, $TRIANGLES triangles, $RUNS runs each" >&2

# Older OpenBLAS builds need these on some CPUs; they slow a current numpy, so unset them here only.
THEIRS=$(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$VENV/bin/python" "$HERE/mesh_load.py" "$STL" "$RUNS")
OURS=$("$BIN" time "$STL" "$RUNS")
echo "trimesh: $THEIRS"
echo "rosi3d:  $OURS"
"$VENV/bin/python" - "$THEIRS" "$OURS" <<'PY'
import json, sys
t, o = json.loads(sys.argv[1]), json.loads(sys.argv[2])
print(f"median trimesh load+merge+adjacency: {t['median_s']:.3f} s "
      f"({t['faces']} faces, {t['vertices']} vertices)")
print(f"median rosi3d read+weld+topology:    {o['median_s']:.3f} s "
      f"({o['faces']} faces, {o['vertices']} vertices)")
print(f"ratio (trimesh / rosi3d): {t['median_s'] / o['median_s']:.1f}x")
PY
