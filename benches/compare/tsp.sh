#!/usr/bin/env bash
# Compare patch ordering: rosi_cover::order (exact <= 10 items, else construction + 2-opt/Or-opt
# local search + iterated kicks) against LKH-3 via PyPI `elkai`, on the same seeded random
# instances (segments in a 1 m cube, each run either way; a closed tour from a home point).
# Prints N, both travel lengths, their ratio and both times (ours: median of RUNS; LKH: one
# solve with RUNS = 1). See tsp.py for the instance and the LKH fixed-edge model.
#
# Usage: benches/compare/tsp.sh [tsp.py options, e.g. --sizes 10,500,5000 --seeds 3]
# Environment: VENV (default /tmp/rosi-tsp-venv), CARGO_TARGET_DIR as usual.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
VENV=${VENV:-/tmp/rosi-tsp-venv}

if [ ! -x "$VENV/bin/python" ]; then
    echo "== creating virtualenv $VENV" >&2
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -c "import elkai" 2>/dev/null || {
    echo "== installing elkai (LKH-3)" >&2
    "$VENV/bin/pip" install --quiet --disable-pip-version-check elkai
}

echo "== building the RoSi3D ordering example (release)" >&2
(cd "$ROOT" && cargo build --quiet --release -p rosi_bench --example order_instance)

"$VENV/bin/python" "$HERE/tsp.py" "$TARGET/release/examples/order_instance" "$@"
