//! Region growing: flattest seeds first, smooth-region re-centring, angle and reference limits.

use std::collections::VecDeque;

use rosi_core::math::Vector3;
use rosi_core::mesh::{Topology, TriMesh};
use rosi_core::FaceId;

use crate::SegmentOptions;

/// What every step of the segmentation reads.
pub(crate) struct Context<'a> {
    pub mesh: &'a TriMesh,
    pub topo: &'a Topology,
    /// Unit face normals (`None` for degenerate faces).
    pub normals: &'a [Option<Vector3>],
    /// Per face: painted at all.
    pub paintable: &'a [bool],
    /// Per face and edge: the neighbour across it when the edge is not a feature edge and the
    /// neighbour is paintable with a normal ([`NONE`] otherwise); see [`smooth_neighbours`].
    pub smooth: &'a [[u32; 3]],
}

/// No neighbour in [`Context::smooth`].
pub(crate) const NONE: u32 = u32::MAX;

/// Per face with a normal, the neighbours region growing may step to: across each edge that
/// is not a feature edge, when the neighbour is paintable and has a normal.
pub(crate) fn smooth_neighbours(
    topo: &Topology,
    feature: &[bool],
    paintable: &[bool],
    normals: &[Option<Vector3>],
) -> Vec<[u32; 3]> {
    (0..topo.face_count())
        .map(|fi| {
            let f = FaceId::from_idx(fi);
            let edges = topo.face_edges(f);
            let mut out = [NONE; 3];
            if normals[fi].is_none() {
                return out;
            }
            for (i, slot) in out.iter_mut().enumerate() {
                if let Some(g) = topo.neighbor(f, i) {
                    let gi = g.idx();
                    if !feature[edges[i].idx()] && paintable[gi] && normals[gi].is_some() {
                        *slot = g.0;
                    }
                }
            }
            out
        })
        .collect()
}

/// Patch labels during the segmentation (labels may become empty; [`crate::optimise::finish`]
/// compacts them).
pub(crate) struct Labels {
    /// The label of every face (`None`: excluded).
    pub face: Vec<Option<u32>>,
    /// Per label: the reference normal.
    pub reference: Vec<Vector3>,
    /// Per label: the seed face.
    pub seed: Vec<FaceId>,
}

impl Labels {
    /// A new label with `reference` and `seed`; returns its number.
    pub fn add(&mut self, reference: Vector3, seed: FaceId) -> u32 {
        self.reference.push(reference);
        self.seed.push(seed);
        u32::try_from(self.reference.len() - 1).unwrap_or(u32::MAX)
    }
}

/// Breadth-first flood from `start` over unlabelled paintable faces with a normal, not across
/// feature edges, with neighbour angle below the tolerance and (if `reference` is given) angle to
/// the reference below the limit. Returns the faces in visiting order.
fn flood(
    ctx: &Context<'_>,
    labels: &Labels,
    start: FaceId,
    cos_tol: f64,
    reference: Option<(Vector3, f64)>,
    stamp: &mut [u32],
    generation: u32,
) -> Vec<FaceId> {
    let mut out = vec![start];
    let mut queue = VecDeque::from([start]);
    stamp[start.idx()] = generation;
    while let Some(f) = queue.pop_front() {
        let Some(nf) = ctx.normals[f.idx()] else {
            continue;
        };
        for &g in &ctx.smooth[f.idx()] {
            if g == NONE {
                continue;
            }
            let gi = g as usize;
            if stamp[gi] == generation || labels.face[gi].is_some() {
                continue;
            }
            let Some(ng) = ctx.normals[gi] else {
                continue;
            };
            if nf.dot(&ng) <= cos_tol {
                continue;
            }
            if let Some((r, cos_ref)) = reference {
                if r.dot(&ng) <= cos_ref {
                    continue;
                }
            }
            stamp[gi] = generation;
            out.push(FaceId(g));
            queue.push_back(FaceId(g));
        }
    }
    out
}

/// Grow the patches; every paintable face gets a label.
pub(crate) fn grow(ctx: &Context<'_>, opts: &SegmentOptions) -> Labels {
    let nf = ctx.mesh.face_count();
    let cos_tol = opts.angle_tolerance.cos();
    let cos_ref = opts.max_reference_deviation.cos();
    let mut labels = Labels {
        face: vec![None; nf],
        reference: Vec::new(),
        seed: Vec::new(),
    };

    // Flatness: the largest normal deviation (1 − cos) to a smooth neighbour.
    let mut order: Vec<(f64, FaceId)> = Vec::with_capacity(nf);
    for f in ctx.mesh.face_ids() {
        if !ctx.paintable[f.idx()] {
            continue;
        }
        let Some(n) = ctx.normals[f.idx()] else {
            continue;
        };
        let mut dev = 0.0f64;
        for &g in &ctx.smooth[f.idx()] {
            if let Some(Some(ng)) = (g != NONE).then(|| ctx.normals[g as usize]) {
                dev = dev.max(1.0 - n.dot(&ng));
            }
        }
        order.push((dev, f));
    }
    // A total order (ties by face id), so an unstable sort gives the same sequence.
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));

    let mut stamp = vec![0u32; nf];
    let mut generation = 0u32;
    for &(_, s) in &order {
        // Re-centring may leave `s` itself outside the grown patch; grow again until it is in.
        while labels.face[s.idx()].is_none() {
            grow_one(
                ctx,
                &mut labels,
                s,
                cos_tol,
                cos_ref,
                &mut stamp,
                &mut generation,
            );
        }
    }

    // Degenerate faces (no normal) join a labelled neighbour; isolated ones get their own label.
    loop {
        let mut changed = false;
        for f in ctx.mesh.face_ids() {
            let fi = f.idx();
            if !ctx.paintable[fi] || labels.face[fi].is_some() {
                continue;
            }
            let adopt = (0..3)
                .filter_map(|i| ctx.topo.neighbor(f, i))
                .find_map(|g| labels.face[g.idx()]);
            if let Some(l) = adopt {
                labels.face[fi] = Some(l);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    for f in ctx.mesh.face_ids() {
        let fi = f.idx();
        if ctx.paintable[fi] && labels.face[fi].is_none() {
            let reference = ctx.normals[fi].unwrap_or_else(Vector3::z);
            let l = labels.add(reference, f);
            labels.face[fi] = Some(l);
        }
    }
    labels
}

/// Grow one patch for the seed candidate `s` (see [`grow`]).
fn grow_one(
    ctx: &Context<'_>,
    labels: &mut Labels,
    s: FaceId,
    cos_tol: f64,
    cos_ref: f64,
    stamp: &mut [u32],
    generation: &mut u32,
) {
    // The smooth region around s, and its face closest to the region's mean normal.
    *generation = generation.wrapping_add(1);
    let region = flood(ctx, labels, s, cos_tol, None, stamp, *generation);
    let mut sum = Vector3::zeros();
    let mut area = 0.0;
    for &f in &region {
        let n = ctx.mesh.face_normal_scaled(f);
        sum += n;
        area += 0.5 * n.norm();
    }
    let mut seed = s;
    if sum.norm() > 0.6 * area {
        if let Some(m) = sum.try_normalize(1e-300) {
            let mut best = f64::MIN;
            for &f in &region {
                if let Some(n) = ctx.normals[f.idx()] {
                    let d = n.dot(&m);
                    if d > best || (d == best && f < seed) {
                        best = d;
                        seed = f;
                    }
                }
            }
        }
    }
    let Some(reference) = ctx.normals[seed.idx()].or(ctx.normals[s.idx()]) else {
        // Unreachable (only faces with a normal are seeds); label s alone so the caller ends.
        let l = labels.add(Vector3::z(), s);
        labels.face[s.idx()] = Some(l);
        return;
    };
    *generation = generation.wrapping_add(1);
    let faces = flood(
        ctx,
        labels,
        seed,
        cos_tol,
        Some((reference, cos_ref)),
        stamp,
        *generation,
    );
    let l = labels.add(reference, seed);
    for f in faces {
        labels.face[f.idx()] = Some(l);
    }
}
