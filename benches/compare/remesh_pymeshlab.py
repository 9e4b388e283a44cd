"""pymeshlab isotropic explicit remeshing for benches/compare/remesh.sh.

Usage: remesh_pymeshlab.py IN.obj OUT.obj TARGET_LENGTH ITERATIONS FEATURE_ANGLE_DEG
Prints one JSON line with the wall and CPU time (all threads) of the filter alone.
"""
import json
import sys
import time

import pymeshlab

src, dst, length, iterations, angle = sys.argv[1:6]
ms = pymeshlab.MeshSet()
ms.load_new_mesh(src)
faces_in = ms.current_mesh().face_number()
absolute = getattr(pymeshlab, "PureValue", None) or getattr(pymeshlab, "AbsoluteValue")
t0, c0 = time.perf_counter(), time.process_time()
ms.meshing_isotropic_explicit_remeshing(
    iterations=int(iterations),
    targetlen=absolute(float(length)),
    featuredeg=float(angle),
)
s, c = time.perf_counter() - t0, time.process_time() - c0
ms.save_current_mesh(dst)
print(json.dumps({"seconds": s, "cpu_seconds": c, "faces_in": faces_in, "faces_out": ms.current_mesh().face_number()}))
