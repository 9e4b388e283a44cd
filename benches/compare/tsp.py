"""Patch ordering: rosi_cover::order against LKH-3 (PyPI `elkai`) on the same random instances.

Instances (seeded, `random.Random`): N segments ("patches" traversed either way) with centres
uniform in [0.1, 0.9]^3 m, uniform random directions and lengths uniform in 0.02-0.2 m, so both
ends lie in the 1 m cube; a home point (0.5, 0.5, 1.2) m above the cube; a closed tour
home -> every segment once, in either direction -> home. The length compared is the travel
(the sum of the legs between segments and from/to home); the segments' own lengths are the same
for every tour and not counted. Both lengths are recomputed here in float from the returned
tours, so neither solver's own bookkeeping is trusted.

LKH model (2N + 1 nodes: home, and both ends of every segment): the textbook fixed-edge trick
on an explicit matrix (TSPLIB FULL_MATRIX, the only explicit format elkai reads; integers in units of 0.1 mm): cost 0 between the
two ends of a segment and distance + M everywhere else (M = 4x the cube's diagonal), so any tour
that leaves a pair edge out pays at least one extra M. The script checks that every segment's
two nodes are adjacent in LKH's tour. (LKH's native FIXED_EDGES_SECTION would avoid the dense
matrix, but the LKH inside elkai 2.0.1 crashes reading it from its stdin problem.) Above
--lkh-popmusic-above segments LKH uses POPMUSIC candidate sets, because its default ascent over a
dense matrix costs O(n^2) per iteration. LKH's time includes parsing the matrix text. On the 2-core team machine (loaded) LKH took
160 s at 1000 and 950 s at 2000 segments; at 5000 the dense (10001)^2 matrix puts it out of reach
of this set-up (hours), so 5000 is measured for ours only unless --lkh-cache holds a result.

Usage: python tsp.py ORDER_INSTANCE_BIN [--sizes 10,50,...] [--seeds 1] [--runs 3]
                     [--lkh-runs 1] [--lkh-max-trials N] [--lkh-popmusic-above 1000]
"""

import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

import elkai  # noqa: F401  (loads the extension; we call its LKH entry point directly)
from elkai import _elkai

HOME = (0.5, 0.5, 1.2)
SCALE = 1e4  # LKH integer units per metre (0.1 mm; keeps tour sums with big-M in 32 bits)


def instance(n, seed):
    rng = random.Random(seed * 1_000_003 + n)
    segs = []
    for _ in range(n):
        c = [0.1 + 0.8 * rng.random() for _ in range(3)]
        while True:
            d = [rng.gauss(0.0, 1.0) for _ in range(3)]
            norm = math.sqrt(sum(x * x for x in d))
            if norm > 1e-6:
                break
        half = 0.5 * (0.02 + 0.18 * rng.random())
        a = [c[k] - d[k] / norm * half for k in range(3)]
        b = [c[k] + d[k] / norm * half for k in range(3)]
        segs.append(a + b)
    return segs


def ours(binary, segs, runs, options):
    inst = {"start": list(HOME), "return_to_start": True, "segments": segs, "options": options}
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(inst, f)
        path = f.name
    out = subprocess.run([binary, path, str(runs)], check=True, capture_output=True, text=True)
    res = json.loads(out.stdout)
    seen = set()
    prev = HOME
    travel = 0.0
    for item, alt in res["visits"]:
        assert item not in seen, f"ours: item {item} twice"
        seen.add(item)
        s = segs[item]
        a, b = (s[:3], s[3:]) if alt == 0 else (s[3:], s[:3])
        travel += math.dist(prev, a)
        prev = b
    travel += math.dist(prev, HOME)
    os.unlink(path)
    assert len(seen) == len(segs), "ours: not every segment visited"
    assert abs(travel - res["length"]) < 1e-6 * max(1.0, travel), (travel, res["length"])
    return travel, res["median_s"], res.get("cpu_median_s"), res["optimal"]


def lkh_problem(segs):
    """The fixed-edge trick on an explicit FULL_MATRIX (integers, 0.1 mm units)."""
    import numpy as np

    pts = np.array([HOME] + [p for s in segs for p in (s[:3], s[3:])])
    dim = len(pts)
    big = int(4 * round(math.dist((0, 0, 0), (1, 1, 1.2)) * SCALE))
    rows = []
    for i in range(dim):
        d = np.rint(np.linalg.norm(pts - pts[i], axis=1) * SCALE).astype(np.int64) + big
        d[i] = 0
        if i > 0:  # nodes 2k+1, 2k+2 are the ends of segment k
            d[i - 1 if i % 2 == 0 else i + 1] = 0
        rows.append(" ".join(map(str, d.tolist())))
    head = (
        "NAME : patches\nTYPE : TSP\n"
        f"DIMENSION : {dim}\nEDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n"
        "EDGE_WEIGHT_SECTION\n"
    )
    return head + "\n".join(rows) + "\nEOF\n", dim


def lkh(segs, runs, max_trials, extra):
    problem, dim = lkh_problem(segs)
    params = f"PROBLEM_FILE = :stdin:\nRUNS = {runs}\nSEED = 1\n"
    if max_trials:
        params += f"MAX_TRIALS = {max_trials}\n"
    params += extra
    t0 = time.perf_counter()
    tour = [i - 1 for i in _elkai.solve_problem(params, problem)]
    dt = time.perf_counter() - t0
    assert sorted(tour) == list(range(dim)), "LKH: not a permutation"
    k = tour.index(0)
    tour = tour[k:] + tour[:k] + [0]
    nodes = [HOME] + [p for s in segs for p in (s[:3], s[3:])]
    travel = 0.0
    pairs = 0
    for u, v in zip(tour, tour[1:]):
        if u > 0 and v > 0 and (u - 1) // 2 == (v - 1) // 2:
            pairs += 1
        else:
            travel += math.dist(nodes[u], nodes[v])
    assert pairs == len(segs), f"LKH broke {len(segs) - pairs} segment pairs"
    return travel, dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("--sizes", default="10,20,50,100,200,500,1000,2000,5000")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--ours-options", default="{}", help="JSON overriding OrderOptions fields")
    ap.add_argument("--lkh-runs", type=int, default=1)
    ap.add_argument("--lkh-max-trials", type=int, default=0, help="0 = LKH default (dimension)")
    ap.add_argument(
        "--lkh-popmusic-above",
        type=int,
        default=1000,
        help="above this many segments use POPMUSIC candidates (the default subgradient ascent "
        "on a dense matrix is quadratic per iteration)",
    )
    ap.add_argument("--lkh-cache", default="", help="JSON file reusing earlier LKH results")
    a = ap.parse_args()
    cache = {}
    if a.lkh_cache and os.path.exists(a.lkh_cache):
        with open(a.lkh_cache) as f:
            cache = json.load(f)
    print(
        f"{'N':>6} {'seed':>4} {'ours m':>10} {'LKH m':>10} {'ours/LKH':>9} "
        f"{'ours s':>9} {'ours cpu':>9} {'LKH s':>9}  note"
    )
    for n in [int(s) for s in a.sizes.split(",")]:
        for seed in range(1, a.seeds + 1):
            segs = instance(n, seed)
            lo, to, tc, opt = ours(a.binary, segs, a.runs, json.loads(a.ours_options))
            extra = "CANDIDATE_SET_TYPE = POPMUSIC\n" if n > a.lkh_popmusic_above else ""
            key = f"{n}-{seed}-{a.lkh_runs}-{a.lkh_max_trials}-{extra.strip()}"
            if a.lkh_cache and key in cache:
                ll, tl = cache[key]
            else:
                ll, tl = lkh(segs, a.lkh_runs, a.lkh_max_trials, extra)
                cache[key] = (ll, tl)
                if a.lkh_cache:
                    with open(a.lkh_cache, "w") as f:
                        json.dump(cache, f)
            note = "ours exact" if opt else ""
            print(
                f"{n:>6} {seed:>4} {lo:>10.4f} {ll:>10.4f} {lo / ll:>9.4f} "
                f"{to:>9.4f} {tc if tc is not None else float('nan'):>9.4f} {tl:>9.3f}  {note}",
                flush=True,
            )


if __name__ == "__main__":
    sys.exit(main())
