"""Time trimesh loading a binary STL with vertex merging and face adjacency.

Usage: python mesh_load.py FILE [RUNS]. Prints one JSON line with the per-run seconds and the
median. Called by mesh_load.sh, which installs trimesh into a virtualenv first.
"""

import json
import statistics
import sys
import time

import trimesh


def main() -> None:
    path = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    times = []
    faces = vertices = adjacency = 0
    for _ in range(max(runs, 1)):
        t0 = time.perf_counter()
        mesh = trimesh.load(path, process=True)  # process=True merges duplicate vertices
        adj = mesh.face_adjacency  # pairs of faces sharing an edge
        times.append(time.perf_counter() - t0)
        faces, vertices, adjacency = len(mesh.faces), len(mesh.vertices), len(adj)
    print(
        json.dumps(
            {
                "trimesh": trimesh.__version__,
                "faces": faces,
                "vertices": vertices,
                "adjacent_pairs": adjacency,
                "runs_s": times,
                "median_s": statistics.median(times),
            }
        )
    )


if __name__ == "__main__":
    main()
