//! Patch optimisation: tiny-patch merging, hole cuts, connected components, final numbering.

use std::collections::{BTreeMap, VecDeque};

use rosi_core::mesh::TriMesh;
use rosi_core::{FaceId, PatchId, VertexId, Warnings};

use crate::frame::{mean_normal, patch_frame, PatchFrame};
use crate::grow::{Context, Labels};
use crate::{Patch, SegmentOptions, Segmentation, STAGE};

/// The faces of every label, in increasing face order.
fn members(labels: &Labels) -> Vec<Vec<FaceId>> {
    let mut m = vec![Vec::new(); labels.reference.len()];
    for (fi, l) in labels.face.iter().enumerate() {
        if let Some(l) = l {
            m[*l as usize].push(FaceId::from_idx(fi));
        }
    }
    m
}

/// A narrow patch merges only into a neighbour whose reference normal is within this angle of
/// the patch's mean normal (cosine of 75°: a plate's 90° side wall never joins its top).
const NARROW_FACING_COS: f64 = 0.258_819_045_102_520_8;

/// The border length of every label: the summed length of the edges of its faces whose other
/// side is another label, an unpainted face or nothing.
fn border_lengths(ctx: &Context<'_>, labels: &Labels) -> Vec<f64> {
    let mut border = vec![0.0; labels.reference.len()];
    for (fi, l) in labels.face.iter().enumerate() {
        let Some(l) = *l else { continue };
        let f = FaceId::from_idx(fi);
        for e in ctx.topo.face_edges(f) {
            let inner = ctx
                .topo
                .edge_faces(e)
                .iter()
                .any(|&g| g != f && labels.face[g.idx()] == Some(l));
            if !inner {
                let k = ctx.topo.edge(e);
                border[l as usize] += (ctx.mesh.position(k.a) - ctx.mesh.position(k.b)).norm();
            }
        }
    }
    border
}

/// Merge patches below the minimum area into the neighbour with the longest shared border whose
/// reference normal admits all their faces; strips below the minimum width the same way, into
/// a neighbour that also faces their way.
pub(crate) fn merge_tiny(
    ctx: &Context<'_>,
    opts: &SegmentOptions,
    labels: &mut Labels,
    warnings: &mut Warnings,
) {
    let cos_ref = opts.max_reference_deviation.cos();
    let mut mem = members(labels);
    let mut area: Vec<f64> = mem
        .iter()
        .map(|fs| fs.iter().map(|&f| ctx.mesh.face_area(f)).sum())
        .collect();
    let border = border_lengths(ctx, labels);
    let narrow: Vec<bool> = area
        .iter()
        .zip(&border)
        .map(|(&a, &b)| b > 0.0 && 2.0 * a / b < opts.min_patch_width)
        .collect();
    let mut order: Vec<(f64, u32)> = area
        .iter()
        .enumerate()
        .filter(|(l, a)| (**a < opts.min_patch_area || narrow[*l]) && !mem[*l].is_empty())
        .map(|(l, a)| (*a, u32::try_from(l).unwrap_or(u32::MAX)))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut kept = 0usize;
    let mut kept_area = 0.0;
    for &(_, l) in &order {
        let li = l as usize;
        let tiny = area[li] < opts.min_patch_area;
        if mem[li].is_empty() || !(tiny || narrow[li]) {
            continue;
        }
        // A strip must face its new patch's way; a tiny patch need not.
        let facing = (!tiny).then(|| mean_normal(ctx.mesh, &mem[li]).0);
        let mut shared: BTreeMap<u32, f64> = BTreeMap::new();
        for &f in &mem[li] {
            for e in ctx.topo.face_edges(f) {
                for &g in ctx.topo.edge_faces(e) {
                    if let Some(m) = labels.face[g.idx()] {
                        if m != l {
                            let k = ctx.topo.edge(e);
                            let len = (ctx.mesh.position(k.a) - ctx.mesh.position(k.b)).norm();
                            *shared.entry(m).or_insert(0.0) += len;
                        }
                    }
                }
            }
        }
        let mut cands: Vec<(f64, u32)> = shared.into_iter().map(|(m, len)| (len, m)).collect();
        cands.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let target = cands.into_iter().map(|(_, m)| m).find(|&m| {
            let r = labels.reference[m as usize];
            facing.is_none_or(|n| n.is_some_and(|n| n.dot(&r) >= NARROW_FACING_COS))
                && mem[li]
                    .iter()
                    .all(|&f| ctx.normals[f.idx()].is_none_or(|n| n.dot(&r) > cos_ref))
        });
        match target {
            Some(m) => {
                let moved = std::mem::take(&mut mem[li]);
                for &f in &moved {
                    labels.face[f.idx()] = Some(m);
                }
                let mi = m as usize;
                mem[mi].extend(moved);
                mem[mi].sort_unstable();
                area[mi] += area[li];
                area[li] = 0.0;
            }
            None if tiny => {
                kept += 1;
                kept_area += area[li];
            }
            None => {}
        }
    }
    if kept > 0 {
        warnings.push(
            STAGE,
            "tiny-patch-kept",
            format!(
                "{kept} patch(es) below the minimum area {:.1} cm² kept ({:.1} cm² in all): no neighbour's reference normal admits their faces",
                opts.min_patch_area * 1e4,
                kept_area * 1e4
            ),
        );
    }
}

/// Split the labels of `faces` (every face of each of those labels, in increasing order) into
/// edge-connected components: the component with the smallest face keeps the label, the others
/// get new labels in the order of their smallest faces. Returns whether anything was split.
fn split_components(ctx: &Context<'_>, labels: &mut Labels, faces: &[FaceId]) -> bool {
    let nf = labels.face.len();
    let mut seen = vec![false; nf];
    let mut first_of_label = vec![true; labels.reference.len()];
    let mut split = false;
    let mut queue = VecDeque::new();
    for &start in faces {
        let Some(l) = labels.face[start.idx()] else {
            continue;
        };
        if seen[start.idx()] {
            continue;
        }
        let target = if first_of_label[l as usize] {
            first_of_label[l as usize] = false;
            l
        } else {
            split = true;
            let reference = labels.reference[l as usize];
            labels.add(reference, start)
        };
        queue.push_back(start);
        seen[start.idx()] = true;
        while let Some(f) = queue.pop_front() {
            labels.face[f.idx()] = Some(target);
            let mut visit = |g: FaceId| {
                let gi = g.idx();
                if !seen[gi] && labels.face[gi] == Some(l) {
                    seen[gi] = true;
                    queue.push_back(g);
                }
            };
            let edges = ctx.topo.face_edges(f);
            for (i, g) in ctx.topo.neighbors(f).into_iter().enumerate() {
                match g {
                    Some(g) => visit(g),
                    // A boundary edge has no other face; a non-manifold one has several.
                    None => ctx.topo.edge_faces(edges[i]).iter().for_each(|&g| visit(g)),
                }
            }
        }
    }
    split
}

/// The boundary of a patch: its loops (as global vertex ids) and its Euler characteristic.
struct Boundary {
    loops: Vec<Vec<VertexId>>,
    euler: i64,
}

/// The boundary of the patch made of `faces` (all labelled `label`), from the mesh's
/// topology: border half-edges (an edge with no other face of the label) traced into loops in
/// the faces' winding; `χ = V − E + F` with `E = (3F + B) / 2` (B border edges).
fn boundary(
    ctx: &Context<'_>,
    labels: &Labels,
    label: u32,
    faces: &[FaceId],
    map: &mut [u32],
) -> Boundary {
    let mesh = ctx.mesh;
    let mut vertices: Vec<VertexId> = Vec::new();
    // Border half-edges (from, to) in face winding.
    let mut half: Vec<(VertexId, VertexId)> = Vec::new();
    for &f in faces {
        let fv = mesh.face(f);
        for v in fv {
            if map[v.idx()] == u32::MAX {
                map[v.idx()] = 0;
                vertices.push(v);
            }
        }
        for (i, e) in ctx.topo.face_edges(f).iter().enumerate() {
            let inner = ctx
                .topo
                .edge_faces(*e)
                .iter()
                .any(|&g| g != f && labels.face[g.idx()] == Some(label));
            if !inner {
                half.push((fv[i], fv[(i + 1) % 3]));
            }
        }
    }
    // Sorted by their start vertex, so the half-edges leaving a vertex are found by search.
    half.sort_unstable();
    let mut used = vec![false; half.len()];
    let mut loops: Vec<Vec<VertexId>> = Vec::new();
    for start in 0..half.len() {
        if used[start] {
            continue;
        }
        let mut lp = Vec::new();
        let mut cur = start;
        loop {
            used[cur] = true;
            let (a, b) = half[cur];
            lp.push(a);
            // The next unused half-edge leaving b.
            let from = half.partition_point(|h| h.0 < b);
            let next = (from..half.len())
                .take_while(|&k| half[k].0 == b)
                .find(|&k| !used[k]);
            match next {
                Some(k) => cur = k,
                None => break,
            }
        }
        loops.push(lp);
    }
    for v in &vertices {
        map[v.idx()] = u32::MAX;
    }
    let to_i64 = |n: usize| i64::try_from(n).unwrap_or(i64::MAX);
    let edges = (3 * faces.len() + half.len()) / 2;
    let euler = to_i64(vertices.len()) - to_i64(edges) + to_i64(faces.len());
    Boundary { loops, euler }
}

fn label_u32(l: usize) -> u32 {
    u32::try_from(l).unwrap_or(u32::MAX)
}

/// Whether a patch is a topological disc (one boundary loop, Euler characteristic 1).
fn is_disc(b: &Boundary) -> bool {
    b.loops.len() == 1 && b.euler == 1
}

/// The mean edge length of `mesh` (0 for a mesh without faces).
fn mean_edge_length(mesh: &TriMesh) -> f64 {
    let mut sum = 0.0;
    for f in mesh.face_ids() {
        let [a, b, c] = mesh.triangle(f);
        sum += (b - a).norm() + (c - b).norm() + (a - c).norm();
    }
    if mesh.face_count() == 0 {
        0.0
    } else {
        sum / (3.0 * mesh.face_count() as f64)
    }
}

/// The `v` coordinates through which a disc patch with border loop `lp` must be cut along `u`
/// so that every cutting plane perpendicular to `u` crosses its border at most twice: the
/// extrema of `u` along the border beyond the global minimum and maximum, after dropping
/// wiggles smaller than `tol`. Empty when the border is monotone.
pub(crate) fn monotone_cuts(
    mesh: &TriMesh,
    lp: &[VertexId],
    frame: &PatchFrame,
    tol: f64,
) -> Vec<f64> {
    let n = lp.len();
    if n < 4 {
        return Vec::new();
    }
    let uv: Vec<[f64; 3]> = lp.iter().map(|v| frame.local(mesh.position(*v))).collect();
    let mut start = 0;
    for (i, c) in uv.iter().enumerate() {
        if c[0] < uv[start][0] {
            start = i;
        }
    }
    // Zig-zag with hysteresis: extrema alternate min, max, min, ...; the first is the global min.
    let mut extrema: Vec<usize> = vec![start];
    let mut looking_max = true;
    let mut cand = start;
    for k in 1..=n {
        let i = (start + k) % n;
        let (u, cu) = (uv[i][0], uv[cand][0]);
        if looking_max {
            if u > cu {
                cand = i;
            } else if u < cu - tol {
                extrema.push(cand);
                looking_max = false;
                cand = i;
            }
        } else if u < cu {
            cand = i;
        } else if u > cu + tol {
            extrema.push(cand);
            looking_max = true;
            cand = i;
        }
    }
    if extrema.len() <= 2 {
        return Vec::new();
    }
    let mut global_max = extrema[1];
    for &e in extrema.iter().skip(1).step_by(2) {
        if uv[e][0] > uv[global_max][0] {
            global_max = e;
        }
    }
    extrema
        .iter()
        .skip(1)
        .filter(|&&e| e != global_max)
        .map(|&e| uv[e][1])
        .collect()
}

/// Cut patches with holes along their sweep direction through every hole, and patches whose
/// border is not monotone along the sweep direction through every extra extremum, then split
/// into components; repeat until every patch is a sliceable disc (or the rounds run out).
pub(crate) fn split_holes(
    ctx: &Context<'_>,
    opts: &SegmentOptions,
    labels: &mut Labels,
    warnings: &mut Warnings,
) {
    let mesh = ctx.mesh;
    let tol = opts.monotone_tolerance.max(2.0 * mean_edge_length(mesh));
    let mut map = vec![u32::MAX; mesh.vertex_count()];
    // Labels are connected here (grown by floods over neighbours, tiny ones merged across a
    // shared edge, degenerate faces adopted by a neighbour), so only cut labels are split.
    // Per label: found to be a sliceable disc, or cutting it changed nothing (either stays so:
    // only labels that are cut get new faces or lose faces).
    let mut settled: Vec<bool> = Vec::new();
    // Per label, once settled: 0 a sliceable disc, 1 not a disc, 2 a disc not monotone.
    let mut verdict: Vec<u8> = Vec::new();
    for _round in 0..opts.max_split_rounds {
        let mem = members(labels);
        settled.resize(mem.len(), false);
        verdict.resize(mem.len(), 0);
        let mut changed = false;
        // The faces of the labels cut in this round: only they can fall apart.
        let mut cut: Vec<FaceId> = Vec::new();
        for (l, faces) in mem.iter().enumerate() {
            if faces.is_empty() || settled[l] {
                continue;
            }
            settled[l] = true;
            let b = boundary(ctx, labels, label_u32(l), faces, &mut map);
            let reference = labels.reference[l];
            let Some(frame) = patch_frame(mesh, faces, &reference) else {
                continue;
            };
            let disc = is_disc(&b);
            let mut cuts: Vec<f64> = if disc {
                monotone_cuts(mesh, &b.loops[0], &frame, tol)
            } else {
                Vec::new()
            };
            verdict[l] = if !disc {
                1
            } else if cuts.is_empty() {
                0
            } else {
                2
            };
            if disc && cuts.is_empty() {
                continue;
            }
            let vcoord = |p: &rosi_core::math::Point3| frame.local(p)[1];
            let centroid_v: Vec<f64> = faces
                .iter()
                .map(|&f| vcoord(&mesh.face_centroid(f)))
                .collect();
            if b.loops.len() >= 2 {
                // The outer loop spans the largest box in (u, v); every other loop is a hole.
                let boxes: Vec<[f64; 4]> = b
                    .loops
                    .iter()
                    .map(|lp| {
                        let mut bx = [f64::MAX, f64::MIN, f64::MAX, f64::MIN];
                        for v in lp {
                            let c = frame.local(mesh.position(*v));
                            bx = [
                                bx[0].min(c[0]),
                                bx[1].max(c[0]),
                                bx[2].min(c[1]),
                                bx[3].max(c[1]),
                            ];
                        }
                        bx
                    })
                    .collect();
                let area = |bx: &[f64; 4]| (bx[1] - bx[0]) * (bx[3] - bx[2]);
                let mut outer = 0;
                for (i, bx) in boxes.iter().enumerate() {
                    if area(bx) > area(&boxes[outer]) {
                        outer = i;
                    }
                }
                for (i, bx) in boxes.iter().enumerate() {
                    if i != outer {
                        cuts.push(0.5 * (bx[2] + bx[3]));
                    }
                }
            }
            let mut bands = band_of(&centroid_v, &mut cuts);
            if bands.iter().all(|&b| b == bands[0]) {
                if disc {
                    // The cuts missed every face (a border extremum between face centroids).
                    continue;
                }
                // No hole to cut through (a handle, a closed piece) or the cuts missed every
                // face: halve the patch at the median.
                let mut sorted = centroid_v.clone();
                sorted.sort_by(f64::total_cmp);
                let mut median = vec![sorted[sorted.len() / 2]];
                bands = band_of(&centroid_v, &mut median);
                if bands.iter().all(|&b| b == bands[0]) {
                    continue;
                }
            }
            changed = true;
            cut.extend_from_slice(faces);
            settled[l] = false;
            let mut new_label: BTreeMap<usize, u32> = BTreeMap::new();
            for (&f, &band) in faces.iter().zip(&bands) {
                if band == bands[0] {
                    continue;
                }
                let nl = *new_label
                    .entry(band)
                    .or_insert_with(|| labels.add(reference, f));
                labels.face[f.idx()] = Some(nl);
            }
        }
        cut.sort_unstable();
        let split = split_components(ctx, labels, &cut);
        if !changed && !split {
            break;
        }
    }
    let mem = members(labels);
    settled.resize(mem.len(), false);
    let (mut left, mut unsliceable) = (0usize, 0usize);
    for (l, fs) in mem.iter().enumerate() {
        if fs.is_empty() {
            continue;
        }
        if settled[l] {
            match verdict[l] {
                1 => left += 1,
                2 => unsliceable += 1,
                _ => {}
            }
            continue;
        }
        let b = boundary(ctx, labels, label_u32(l), fs, &mut map);
        if !is_disc(&b) {
            left += 1;
        } else if patch_frame(mesh, fs, &labels.reference[l])
            .is_some_and(|fr| !monotone_cuts(mesh, &b.loops[0], &fr, tol).is_empty())
        {
            unsliceable += 1;
        }
    }
    if unsliceable > 0 {
        warnings.push(
            STAGE,
            "patch-not-monotone",
            format!(
                "{unsliceable} patch(es) still have a border that some cutting planes cross more than twice after {} rounds of cutting; their strokes are split where needed",
                opts.max_split_rounds
            ),
        );
    }
    if left > 0 {
        warnings.push(
            STAGE,
            "patch-not-simply-connected",
            format!(
                "{left} patch(es) still have holes after {} rounds of cutting",
                opts.max_split_rounds
            ),
        );
    }
}

/// The band of every value between sorted, deduplicated cut positions.
fn band_of(values: &[f64], cuts: &mut Vec<f64>) -> Vec<usize> {
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
    values
        .iter()
        .map(|v| cuts.partition_point(|c| c < v))
        .collect()
}

/// Compact the labels into numbered patches ordered by their smallest face.
pub(crate) fn finish(ctx: &Context<'_>, labels: &Labels) -> Segmentation {
    let mem = members(labels);
    let mut order: Vec<usize> = (0..mem.len()).filter(|&l| !mem[l].is_empty()).collect();
    order.sort_by_key(|&l| mem[l][0]);
    let mut id_of_label = vec![None; mem.len()];
    let mut patches = Vec::with_capacity(order.len());
    for (i, &l) in order.iter().enumerate() {
        let id = PatchId::from_idx(i);
        id_of_label[l] = Some(id);
        let faces = mem[l].clone();
        let reference = labels.reference[l];
        let (mean, area) = mean_normal(ctx.mesh, &faces);
        let seed = if faces.binary_search(&labels.seed[l]).is_ok() {
            labels.seed[l]
        } else {
            faces[0]
        };
        patches.push(Patch {
            id,
            faces,
            area,
            mean_normal: mean.unwrap_or(reference),
            reference_normal: reference,
            seed,
        });
    }
    let patch_of_face: Vec<Option<PatchId>> = labels
        .face
        .iter()
        .map(|l| l.and_then(|l| id_of_label[l as usize]))
        .collect();
    let excluded = patch_of_face
        .iter()
        .enumerate()
        .filter(|(_, p)| p.is_none())
        .map(|(i, _)| FaceId::from_idx(i))
        .collect();
    Segmentation {
        patch_of_face,
        patches,
        excluded,
    }
}
