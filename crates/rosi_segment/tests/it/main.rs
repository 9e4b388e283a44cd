//! Integration tests of the segmentation.
#![allow(
    clippy::unwrap_used,
    reason = "tests and their helpers unwrap on purpose: a panic is a test failure"
)]

mod invariants;
mod shapes;

use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::{Topology, TriMesh};
use rosi_core::{FaceId, Warnings};
use rosi_segment::{segment, SegmentOptions, Segmentation};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

/// Generate `kind` at about `target` triangles.
pub fn shape(kind: ShapeKind, target: usize) -> TriMesh {
    generate(kind, &ShapeOptions::default().with_target_triangles(target))
}

/// Segment with `opts`, returning the warnings too.
pub fn run(mesh: &TriMesh, opts: &SegmentOptions) -> (Segmentation, Warnings) {
    let mut w = Warnings::new();
    let s = segment(mesh, opts, &mut w);
    (s, w)
}

/// A UV sphere of radius `r` centred at `(0, 0, r)`, outward normals.
pub fn sphere(r: f64, rings: usize, sectors: usize) -> TriMesh {
    let mut pos = vec![Point3::new(0.0, 0.0, 2.0 * r)];
    for i in 1..rings {
        let th = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..sectors {
            let ph = std::f64::consts::TAU * j as f64 / sectors as f64;
            pos.push(Point3::new(
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r + r * th.cos(),
            ));
        }
    }
    pos.push(Point3::new(0.0, 0.0, 0.0));
    let south = u32::try_from(pos.len() - 1).unwrap();
    let idx = |i: usize, j: usize| u32::try_from(1 + (i - 1) * sectors + j % sectors).unwrap();
    let mut faces = Vec::new();
    for j in 0..sectors {
        faces.push([0, idx(1, j), idx(1, j + 1)]);
        faces.push([idx(rings - 1, j), south, idx(rings - 1, j + 1)]);
    }
    for i in 1..rings - 1 {
        for j in 0..sectors {
            faces.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            faces.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    TriMesh::from_arrays(pos, faces).unwrap()
}

/// The boundary loop count and Euler characteristic of a set of faces.
pub fn disc_figures(mesh: &TriMesh, faces: &[FaceId]) -> (usize, i64, usize) {
    let mut map = std::collections::BTreeMap::new();
    let mut pos = Vec::new();
    let mut fs = Vec::new();
    for &f in faces {
        let fv = mesh.face(f).map(|v| {
            *map.entry(v).or_insert_with(|| {
                pos.push(*mesh.position(v));
                u32::try_from(pos.len() - 1).unwrap()
            })
        });
        fs.push(fv);
    }
    let sub = TriMesh::from_arrays(pos, fs).unwrap();
    let t = Topology::build(&sub);
    let euler = sub.vertex_count() as i64 - t.edge_count() as i64 + sub.face_count() as i64;
    (t.boundary_loops().len(), euler, t.components().1)
}

/// Check every invariant of a segmentation; returns a description of the first violation.
pub fn check(mesh: &TriMesh, seg: &Segmentation, opts: &SegmentOptions) -> Result<(), String> {
    let nf = mesh.face_count();
    if seg.patch_of_face.len() != nf {
        return Err("patch_of_face has the wrong length".into());
    }
    let mut count = vec![0usize; nf];
    for (i, p) in seg.patches.iter().enumerate() {
        if p.id.idx() != i {
            return Err(format!("patch {i} has id {}", p.id));
        }
        if p.faces.is_empty() {
            return Err(format!("patch {i} is empty"));
        }
        for &f in &p.faces {
            count[f.idx()] += 1;
            if seg.patch_of_face[f.idx()] != Some(p.id) {
                return Err(format!(
                    "face {f} listed in patch {i} but labelled otherwise"
                ));
            }
            if let Some(n) = mesh.face_normal(f) {
                if n.dot(&p.reference_normal) <= opts.max_reference_deviation.cos() {
                    return Err(format!(
                        "face {f} is ≥ the limit from patch {i}'s reference"
                    ));
                }
            }
        }
        let area: f64 = p.faces.iter().map(|&f| mesh.face_area(f)).sum();
        if (area - p.area).abs() > 1e-12 * (1.0 + area) {
            return Err(format!("patch {i} area {} ≠ {area}", p.area));
        }
        let (loops, euler, comps) = disc_figures(mesh, &p.faces);
        if comps != 1 || loops != 1 || euler != 1 {
            return Err(format!(
                "patch {i} ({} faces) is not a disc: {comps} components, {loops} loops, χ = {euler}",
                p.faces.len()
            ));
        }
    }
    let mut excluded_area = 0.0;
    for f in mesh.face_ids() {
        let painted = seg.patch_of_face[f.idx()].is_some();
        if painted && count[f.idx()] != 1 {
            return Err(format!("face {f} is in {} patches", count[f.idx()]));
        }
        if !painted {
            excluded_area += mesh.face_area(f);
            if seg.excluded.binary_search(&f).is_err() {
                return Err(format!(
                    "face {f} has no patch but is not listed as excluded"
                ));
            }
        }
        let table = opts.table_height.unwrap_or_else(|| {
            mesh.positions()
                .iter()
                .map(|p| p.z)
                .fold(f64::INFINITY, f64::min)
        });
        let down = mesh.face_normal(f).is_some_and(|n| {
            let resting = n.z < -opts.contact_angle.cos()
                && mesh
                    .triangle(f)
                    .iter()
                    .all(|p| p.z - table <= opts.contact_tolerance);
            resting
                || opts
                    .down_facing_limit
                    .is_some_and(|l| n.dot(&Vector3::z()) < l)
        });
        if down == painted {
            return Err(format!(
                "face {f}: facing down = {down}, painted = {painted}"
            ));
        }
    }
    let total = seg.painted_area() + excluded_area;
    if (total - mesh.area()).abs() > 1e-9 * mesh.area() {
        return Err(format!("areas {total} ≠ mesh area {}", mesh.area()));
    }
    Ok(())
}

/// How often the border loops of `faces` cross the plane `u · p = c`, for `planes` planes
/// evenly inside the patch's extent along `frame.u`; the largest count.
pub fn max_plane_crossings(
    mesh: &TriMesh,
    faces: &[FaceId],
    frame: &rosi_segment::PatchFrame,
    planes: usize,
) -> usize {
    let mut map = std::collections::BTreeMap::new();
    let mut pos = Vec::new();
    let mut fs = Vec::new();
    for &f in faces {
        let fv = mesh.face(f).map(|v| {
            *map.entry(v).or_insert_with(|| {
                pos.push(*mesh.position(v));
                u32::try_from(pos.len() - 1).unwrap()
            })
        });
        fs.push(fv);
    }
    let sub = TriMesh::from_arrays(pos, fs).unwrap();
    let loops = Topology::build(&sub).boundary_loops();
    let mut worst = 0;
    for k in 0..planes {
        let t = (k as f64 + 0.5) / planes as f64;
        let c = frame.min[0] + t * (frame.max[0] - frame.min[0]) + 1e-7;
        let mut n = 0;
        for lp in &loops {
            let u: Vec<f64> = lp
                .vertices
                .iter()
                .map(|v| frame.local(sub.position(*v))[0] - c)
                .collect();
            for i in 0..u.len() {
                if (u[i] < 0.0) != (u[(i + 1) % u.len()] < 0.0) {
                    n += 1;
                }
            }
        }
        worst = worst.max(n);
    }
    worst
}

/// A flat sheet on z = 0 made of `cell`-sized squares over `[0, w] × [0, h]`, without the
/// squares whose centre satisfies `cut`.
pub fn sheet(w: f64, h: f64, cell: f64, cut: impl Fn(f64, f64) -> bool) -> TriMesh {
    let nx = (w / cell).round() as usize;
    let ny = (h / cell).round() as usize;
    let id = |i: usize, j: usize| u32::try_from(j * (nx + 1) + i).unwrap();
    let mut pos = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            pos.push(Point3::new(i as f64 * cell, j as f64 * cell, 0.0));
        }
    }
    let mut faces = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if cut((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell) {
                continue;
            }
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let mut m = TriMesh::from_arrays(pos, faces).unwrap();
    rosi_core::mesh::repair::remove_unreferenced_vertices(&mut m);
    m
}
