//! Coverage check: does every point of the painted surface lie within the tool radius of a
//! stroke?

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;
use rosi_core::path::{SegmentKind, TaskPath};
use rosi_segment::Segmentation;
use serde::{Deserialize, Serialize};

use crate::grid::SegmentProximity;

/// The result of [`coverage`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoverageReport {
    /// Sample points on the painted faces (their vertices and a lattice inside each face).
    pub samples: usize,
    /// Samples farther than the tool radius from every stroke.
    pub uncovered: usize,
    /// The largest distance of a sample from its nearest stroke (m; capped at twice the tool
    /// radius).
    pub worst: f64,
    /// The tool radius checked against (m).
    pub radius: f64,
    /// The first uncovered sample, if any (for messages).
    pub first_uncovered: Option<Point3>,
}

impl CoverageReport {
    /// Whether every sample is covered.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.uncovered == 0
    }
}

/// Check `path` against the painted faces of `seg` on `mesh`: sample points at most `spacing`
/// apart on every painted face (its vertices, so borders and edges are included, and a
/// barycentric lattice inside), and measure each sample's distance to the strokes' surface
/// polylines (the points the spray axis aims at, overspray extensions included). The distance
/// is the straight one between surface points; on surfaces curved much less than the tool
/// radius it equals the distance on the surface within a few per cent, and it never exceeds it.
#[must_use]
pub fn coverage(
    mesh: &TriMesh,
    seg: &Segmentation,
    path: &TaskPath,
    spacing: f64,
) -> CoverageReport {
    let r = path.tool_radius;
    let mut segs = Vec::new();
    for s in path
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Stroke)
    {
        for w in s.points.windows(2) {
            segs.push([w[0].surface, w[1].surface]);
        }
        if let [p] = s.points.as_slice() {
            segs.push([p.surface, p.surface]);
        }
    }
    let grid = SegmentProximity::new(segs, r);
    let mut report = CoverageReport {
        samples: 0,
        uncovered: 0,
        worst: 0.0,
        radius: r,
        first_uncovered: None,
    };
    let check = |p: Point3, report: &mut CoverageReport| {
        let d = grid.distance(&p, 2.0 * r);
        report.samples += 1;
        report.worst = report.worst.max(d);
        if d > r * (1.0 + 1e-9) {
            report.uncovered += 1;
            report.first_uncovered.get_or_insert(p);
        }
    };
    let mut vertex_done = vec![false; mesh.vertex_count()];
    for f in mesh.face_ids() {
        if seg.patch_of_face[f.idx()].is_none() {
            continue;
        }
        for v in mesh.face(f) {
            if !vertex_done[v.idx()] {
                vertex_done[v.idx()] = true;
                check(*mesh.position(v), &mut report);
            }
        }
        let [a, b, c] = mesh.triangle(f);
        let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
        let k = ((longest / spacing.max(1e-6)).ceil() as usize).clamp(1, 64);
        let kf = k as f64;
        for i in 0..k {
            for j in 0..k - i {
                let (x, y) = ((i as f64 + 1.0 / 3.0) / kf, (j as f64 + 1.0 / 3.0) / kf);
                check(a + (b - a) * x + (c - a) * y, &mut report);
                if i + j + 2 <= k {
                    let (x, y) = ((i as f64 + 2.0 / 3.0) / kf, (j as f64 + 2.0 / 3.0) / kf);
                    check(a + (b - a) * x + (c - a) * y, &mut report);
                }
            }
        }
    }
    report
}
