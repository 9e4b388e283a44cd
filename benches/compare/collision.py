#!/usr/bin/env python3
"""Full-pose collision checks with FCL (PyPI python-fcl) on the scene and poses exported by
`crates/rosi_bench/examples/collision_scene.rs`, for comparison with rosi_collision.

Semantics (the same as rosi_collision): a pose collides when a robot body comes closer than the
clearance to the workpiece, the table, the other robot (at home) or, for bodies above link 1,
the floor; when the nozzle sphere touches the workpiece; or when a self-collision pair comes
closer than the clearance. Clearance is modelled the usual FCL way, by inflating shapes
(robot bodies by the clearance against the environment, by half of it for self pairs); that is
exact for capsules and slightly conservative at box corners. FCL's mesh is a surface (BVHModel,
OBBRSS), so a body entirely inside the part is not found — rosi_collision finds it.

FCL is given every body's world transform precomputed (no kinematics in its timing); the timed
loop is: set transforms, update the broad-phase managers, collide robot-vs-environment, nozzle,
self pairs, stopping at the first hit. Python glue per pose is part of its time.
"""

import json
import sys
import time

import fcl
import numpy as np


def quat_from_z(d):
    """Unit quaternion [w, x, y, z] turning +z onto direction d."""
    n = np.linalg.norm(d)
    if n < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    d = d / n
    z = np.array([0.0, 0.0, 1.0])
    c = float(np.dot(z, d))
    if c < -1.0 + 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])
    axis = np.cross(z, d)
    w = 1.0 + c
    q = np.array([w, axis[0], axis[1], axis[2]])
    return q / np.linalg.norm(q)


# python-fcl collision objects hold raw pointers to their geometries and transforms: keep
# every one alive for the whole run (otherwise it segfaults at random).
_KEEP = []


def geometry(shape, grow):
    """An FCL geometry for an exported shape grown by `grow`, and a function giving its
    transform for a placed instance of the same body."""
    if shape["kind"] == "capsule":
        a, b = np.array(shape["a"]), np.array(shape["b"])
        r = shape["r"] + grow
        length = float(np.linalg.norm(b - a))
        g = fcl.Sphere(r) if length < 1e-9 else fcl.Capsule(r, length)
    else:
        h = np.array(shape["half"]) + grow
        g = fcl.Box(*(2.0 * h))
    _KEEP.append(g)
    return g


def transform(shape):
    if shape["kind"] == "capsule":
        a, b = np.array(shape["a"]), np.array(shape["b"])
        return fcl.Transform(quat_from_z(b - a), 0.5 * (a + b))
    return fcl.Transform(np.array(shape["q_wxyz"]), np.array(shape["t"]))


def main():
    path = sys.argv[1]
    with open(path) as f:
        scene = json.load(f)
    c = scene["clearance"]

    verts = np.array(scene["part"]["vertices"], dtype=float)
    tris = np.array(scene["part"]["triangles"], dtype=int)

    def part_mesh():
        """A new BVH model of the part (python-fcl objects own their geometry, so none is
        shared between two objects)."""
        m = fcl.BVHModel()
        m.beginModel(len(verts), len(tris))
        m.addSubModel(verts, tris)
        m.endModel()
        _KEEP.append(m)
        return m

    part_geom = part_mesh()
    part_tf = fcl.Transform()
    part = fcl.CollisionObject(part_geom, part_tf)

    def environment():
        """Fresh objects for one manager (an object is never shared between managers)."""
        shapes = list(scene["other_robot"])
        if scene["table"] is not None:
            shapes.append(scene["table"])
        gts = [(geometry(sh, 0.0), transform(sh)) for sh in shapes]
        _KEEP.append(gts)
        identity = fcl.Transform()
        _KEEP.append(identity)
        objs = [fcl.CollisionObject(part_mesh(), identity)]
        objs += [fcl.CollisionObject(g, t) for g, t in gts]
        _KEEP.append(objs)
        m = fcl.DynamicAABBTreeCollisionManager()
        m.registerObjects(objs)
        m.setup()
        return m

    # The floor stays out of the broad phase (its infinite box crashes FCL's dynamic AABB tree
    # at random); moving bodies are tested against it one by one.
    env_grounded = environment()
    env_moving = environment()
    floor = None
    if scene["floor_z"] == scene["floor_z"]:  # not NaN
        plane = fcl.Halfspace(np.array([0.0, 0.0, 1.0]), scene["floor_z"])
        floor_tf = fcl.Transform()
        _KEEP.append((plane, floor_tf))
        floor = fcl.CollisionObject(plane, floor_tf)

    poses = scene["poses"]
    bodies0 = poses[0]["bodies"]
    roles = [b["role"] for b in bodies0]
    # One object per body and use: grown by c (against the environment), by c/2 (self pairs).
    full = []
    half = []
    for b in bodies0:
        grow = 0.0 if b["role"] == "nozzle" else c
        t0, t1 = fcl.Transform(), fcl.Transform()
        _KEEP.append((t0, t1))
        full.append(fcl.CollisionObject(geometry(b["shape"], grow), t0))
        half.append(fcl.CollisionObject(geometry(b["shape"], 0.5 * c), t1))
    moving = [full[i] for i, r in enumerate(roles) if r == "moving"]
    grounded = [full[i] for i, r in enumerate(roles) if r == "grounded"]
    nozzle = [full[i] for i, r in enumerate(roles) if r == "nozzle"]
    mgr_moving = fcl.DynamicAABBTreeCollisionManager()
    mgr_moving.registerObjects(moving)
    mgr_moving.setup()
    mgr_grounded = fcl.DynamicAABBTreeCollisionManager()
    mgr_grounded.registerObjects(grounded)
    mgr_grounded.setup()
    pairs = [tuple(p) for p in scene["self_pairs"]]

    # Transforms precomputed outside the timing.
    tfs = [[transform(b["shape"]) for b in p["bodies"]] for p in poses]
    req = fcl.CollisionRequest()
    res = fcl.CollisionResult()

    def check(tf):
        for i, t in enumerate(tf):
            full[i].setTransform(t)
            half[i].setTransform(t)
        mgr_moving.update()
        mgr_grounded.update()
        d = fcl.CollisionData()
        mgr_moving.collide(env_moving, d, fcl.defaultCollisionCallback)
        if d.result.is_collision:
            return False
        if floor is not None:
            for o in moving:
                if fcl.collide(o, floor, req, fcl.CollisionResult()) > 0:
                    return False
        d = fcl.CollisionData()
        mgr_grounded.collide(env_grounded, d, fcl.defaultCollisionCallback)
        if d.result.is_collision:
            return False
        for n in nozzle:
            if fcl.collide(n, part, req, fcl.CollisionResult()) > 0:
                return False
        for a, b in pairs:
            if fcl.collide(half[a], half[b], req, fcl.CollisionResult()) > 0:
                return False
        return True

    runs = []
    answers = None
    for _ in range(3):
        t0 = time.perf_counter()
        answers = [check(tf) for tf in tfs]
        runs.append(time.perf_counter() - t0)
    runs.sort()
    ours = [p["ours"] == "free" for p in poses]
    agree = sum(1 for a, b in zip(answers, ours) if a == b)
    only_ours = [p["ours"] for p, a, b in zip(poses, answers, ours) if a and not b]
    only_fcl = sum(1 for a, b in zip(answers, ours) if b and not a)
    kinds = {}
    for k in only_ours:
        kinds[k] = kinds.get(k, 0) + 1
    del res
    print(
        f"python-fcl {fcl.__version__ if hasattr(fcl, '__version__') else ''}: {len(poses)} poses "
        f"({sum(answers)} free), 1 thread, median of 3: {len(poses) / runs[1]:.0f} poses/s; "
        f"agreement with rosi_collision {agree}/{len(poses)} "
        f"(collides only for rosi_collision: {dict(sorted(kinds.items()))}; only for FCL: {only_fcl})"
    )


if __name__ == "__main__":
    main()
