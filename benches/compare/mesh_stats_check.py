"""Cross-check `rosi3d mesh-stats --json` against an independent implementation (trimesh + numpy).

Usage: python mesh_stats_check.py ROSI3D FILE...   (mesh files in millimetres)
Prints one line per figure and file; exits 1 if any figure disagrees beyond its tolerance.
"""
import json
import subprocess
import sys

import numpy as np
import trimesh


def ours(rosi3d, path):
    out = subprocess.run([rosi3d, "mesh-stats", path, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def theirs(path):
    m = trimesh.load(path, process=True, force="mesh")
    faces = m.faces
    v = m.vertices
    used = np.unique(faces.ravel())
    edges = np.sort(m.edges, axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    # Valence: distinct edges per used vertex.
    deg = np.bincount(uniq.ravel(), minlength=len(v))[used]
    # Inradius / circumradius ratio per face: 4 (s-a)(s-b)(s-c) / (abc).
    p = v[faces]
    a = np.linalg.norm(p[:, 1] - p[:, 2], axis=1)
    b = np.linalg.norm(p[:, 2] - p[:, 0], axis=1)
    c = np.linalg.norm(p[:, 0] - p[:, 1], axis=1)
    s = 0.5 * (a + b + c)
    prod = np.clip((s - a) * (s - b) * (s - c), 0, None)
    ratio = np.clip(np.where(a * b * c > 0, 4 * prod / np.where(a * b * c > 0, a * b * c, 1), 0), 0, 0.5)
    comps = trimesh.graph.connected_components(m.face_adjacency, nodes=np.arange(len(faces)), min_len=1)
    boundary_edges = int((counts == 1).sum())
    return {
        "triangles": len(faces),
        "vertices": len(used),
        "edges": len(uniq),
        "area_mm2": float(m.area),
        "signed_volume_mm3": float(m.volume) if m.is_watertight else float(np.sum(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2]))) / 6.0),
        "components": len(comps),
        "boundary_edges": boundary_edges,
        "non_manifold_edges": int((counts > 2).sum()),
        "valence.mean": float(deg.mean()),
        "valence.max": int(deg.max()),
        "valence.variance": float(deg.var()),
        "radius_ratio.min": float(ratio.min()),
        "radius_ratio.p5": float(np.percentile(ratio, 5)),
        "radius_ratio.median": float(np.median(ratio)),
        "bbox_min_mm": list(map(float, v[used].min(axis=0))),
        "bbox_max_mm": list(map(float, v[used].max(axis=0))),
    }


def get(d, key):
    for k in key.split("."):
        d = d[k]
    return d


def main():
    rosi3d, files = sys.argv[1], sys.argv[2:]
    bad = 0
    for f in files:
        o, t = ours(rosi3d, f), theirs(f)
        print(f"== {f}")
        for key, ref in t.items():
            got = get(o, key)
            if isinstance(ref, list):
                ok = all(abs(x - y) <= 1e-6 * max(1.0, abs(y)) for x, y in zip(got, ref))
            elif isinstance(ref, int):
                ok = got == ref
            else:
                ok = abs(got - ref) <= 1e-6 * max(1.0, abs(ref))
            bad += not ok
            print(f"  {'ok ' if ok else 'BAD'} {key:<22} ours {got!s:<28} trimesh {ref}")
    print(f"{bad} disagreements")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
