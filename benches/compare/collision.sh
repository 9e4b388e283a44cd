#!/usr/bin/env bash
# Compare full-pose collision checks: rosi_collision (check_poses on all cores and a one-thread
# loop, forward kinematics included) against FCL via PyPI `python-fcl` (one thread, transforms
# precomputed), on the same scene (default cell, demonstrator with TRIANGLES triangles on the
# table) and the same seeded random poses of one robot inside its limits. Both lines are
# printed by this one run; collision.py also prints how often the two agree.
#
# Usage: benches/compare/collision.sh [POSES (5000)] [TRIANGLES (20000)] [ROBOT index (0)]
# Environment: VENV (default /tmp/rosi-fcl-venv), CARGO_TARGET_DIR as usual.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
VENV=${VENV:-/tmp/rosi-fcl-venv}
POSES=${1:-5000}
TRIANGLES=${2:-20000}
ROBOT=${3:-0}

if [ ! -x "$VENV/bin/python" ]; then
    echo "== creating virtualenv $VENV" >&2
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -c "import fcl, numpy" 2>/dev/null || {
    echo "== installing python-fcl" >&2
    "$VENV/bin/pip" install --quiet --disable-pip-version-check python-fcl numpy
}

echo "== building the RoSi3D collision scene example (release)" >&2
(cd "$ROOT" && cargo build --quiet --release -p rosi_bench --example collision_scene)

SCENE=$(mktemp --suffix=.json)
trap 'rm -f "$SCENE"' EXIT
"$TARGET/release/examples/collision_scene" "$SCENE" "$POSES" "$TRIANGLES" "$ROBOT"
"$VENV/bin/python" "$HERE/collision.py" "$SCENE"
