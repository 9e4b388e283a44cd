//! Raster strokes of one patch: cutting planes perpendicular to the patch frame's `u`, spaced so
//! that neighbouring strokes are at most the stroke spacing apart *on the surface*, stroke ends
//! extended past outer edges and stopped at borders shared with other patches.

use rosi_coat::{Footprint, GunState, SourceEval, SourceModel, DEFAULT_MAX_RANGE};
use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::{EdgeKey, Topology, TriMesh};
use rosi_core::path::PathPoint;
use rosi_core::{FaceId, PatchId};
use rosi_segment::{Patch, PatchFrame, Segmentation};

use crate::grid::{MeshProximity, PointGrid};
use crate::slice::{slice, CutLine, CutPoint};
use crate::{CoverOptions, StrokeDirection, ToolParams};

/// The strokes of one patch, in sweep order (along the frame's `u`), each running towards
/// `+v` (before zig-zag linking reverses every other one).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchRaster {
    /// The patch.
    pub patch: PatchId,
    /// The strokes: TCP points at the stand-off, `on_part = false` on overspray extensions.
    pub strokes: Vec<Vec<PathPoint>>,
}

/// How a stroke ends where its cut line leaves the patch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EndKind {
    /// An outer edge of the part (a mesh boundary or a convex sharp edge): extend past it.
    Outer,
    /// A smooth border with another painted patch: stop there, trimmed by the shared trim.
    Shared,
    /// A concave sharp edge or a smooth border to an unpainted face: stop at the border.
    Stop,
}

pub(crate) struct RasterContext<'a> {
    pub mesh: &'a TriMesh,
    pub topo: &'a Topology,
    pub seg: &'a Segmentation,
    pub tool: &'a ToolParams,
    pub opts: &'a CoverOptions,
    /// Distance queries for the clear-extension check (`None`: no check).
    pub prox: Option<&'a MeshProximity<'a>>,
}

/// Largest step of the sphere tracing in [`RasterContext::spray_hits_part`] (m).
pub(crate) const RAY_STEP_LIMIT: f64 = 0.05;

/// A ray counts as hitting the part when it comes this close to it (m).
const RAY_HIT: f64 = 0.001;

/// The cutting-plane positions along `frame.u` for `faces`: the surface distance between
/// neighbouring planes is estimated per band of the sweep from the steepest face there
/// (`|∇u|` on the surface is `sqrt(1 − (u·n)²)`, bounded below by `min_gradient`), and the
/// planes are spread evenly in that surface distance, with at most half a spacing before the
/// first and after the last.
#[must_use]
pub fn plane_positions(
    mesh: &TriMesh,
    faces: &[FaceId],
    frame: &PatchFrame,
    spacing: f64,
    min_gradient: f64,
) -> Vec<f64> {
    let u0 = frame.origin.coords.dot(&frame.u);
    let (lo, hi) = (u0 + frame.min[0], u0 + frame.max[0]);
    let extent = hi - lo;
    if extent.is_nan() || spacing.is_nan() || extent <= 0.0 || spacing <= 0.0 {
        return vec![0.5 * (lo + hi)];
    }
    let bins = ((extent / spacing * 8.0).ceil() as usize).clamp(1, 100_000);
    let width = extent / bins as f64;
    let mut grad = vec![1.0f64; bins];
    let bin = |x: f64| (((x - lo) / width).floor().max(0.0) as usize).min(bins - 1);
    for &f in faces {
        let Some(n) = mesh.face_normal(f) else {
            continue;
        };
        let g = (1.0 - n.dot(&frame.u).powi(2))
            .max(0.0)
            .sqrt()
            .max(min_gradient);
        let t = mesh.triangle(f);
        let us = t.map(|p| p.coords.dot(&frame.u));
        let (a, b) = (us[0].min(us[1]).min(us[2]), us[0].max(us[1]).max(us[2]));
        for slot in &mut grad[bin(a)..=bin(b)] {
            *slot = slot.min(g);
        }
    }
    // Cumulative surface distance at the bin borders.
    let mut cum = Vec::with_capacity(bins + 1);
    cum.push(0.0);
    for g in &grad {
        let last = cum.last().copied().unwrap_or(0.0);
        cum.push(last + width / g);
    }
    let total = cum.last().copied().unwrap_or(0.0);
    let n = ((total / spacing).ceil() as usize).max(1);
    let first = 0.5 * (total - (n - 1) as f64 * spacing);
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let s = first + k as f64 * spacing;
        while j + 1 < bins && cum[j + 1] < s {
            j += 1;
        }
        let t = ((s - cum[j]) / (cum[j + 1] - cum[j])).clamp(0.0, 1.0);
        let c = lo + (j as f64 + t) * width;
        out.push(c.clamp(lo + 1e-9 * extent, hi - 1e-9 * extent));
    }
    out
}

/// A point of a stroke before offsetting.
#[derive(Clone, Copy, Debug)]
struct SurfPoint {
    p: Point3,
    n: Vector3,
    on_part: bool,
}

fn resample(points: &[CutPoint], spacing: f64) -> Vec<SurfPoint> {
    let mut cum = vec![0.0];
    for w in points.windows(2) {
        let l = cum.last().copied().unwrap_or(0.0);
        cum.push(l + (w[1].p - w[0].p).norm());
    }
    let total = cum.last().copied().unwrap_or(0.0);
    let m = ((total / spacing).ceil() as usize).max(1);
    let mut out = Vec::with_capacity(m + 1);
    let mut j = 0;
    for i in 0..=m {
        let s = total * i as f64 / m as f64;
        while j + 2 < points.len() && cum[j + 1] < s {
            j += 1;
        }
        let len = cum[j + 1] - cum[j];
        let t = if len > 0.0 {
            ((s - cum[j]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (&points[j], &points[j + 1]);
        let n = (a.n * (1.0 - t) + b.n * t)
            .try_normalize(1e-12)
            .unwrap_or(a.n);
        out.push(SurfPoint {
            p: a.p + (b.p - a.p) * t,
            n,
            on_part: true,
        });
    }
    out
}

impl RasterContext<'_> {
    /// How the cut line ends at `point` in `face`.
    fn end_kind(&self, face: FaceId, edge: EdgeKey, point: &Point3) -> EndKind {
        let Some(e) = self.topo.find_edge(edge.a, edge.b) else {
            return EndKind::Outer;
        };
        let Some(&g) = self.topo.edge_faces(e).iter().find(|&&g| g != face) else {
            return EndKind::Outer;
        };
        let (Some(nf), Some(ng)) = (self.mesh.face_normal(face), self.mesh.face_normal(g)) else {
            return EndKind::Stop;
        };
        let painted = self.seg.patch_of_face[g.idx()].is_some();
        if nf.dot(&ng) >= self.opts.sharp_angle.cos() {
            return if painted {
                EndKind::Shared
            } else {
                EndKind::Stop
            };
        }
        let convex = (self.mesh.face_centroid(g) - point).dot(&nf) < 0.0;
        if convex {
            EndKind::Outer
        } else {
            EndKind::Stop
        }
    }

    /// Whether the spray axis from `tcp` along `dir` meets the part within
    /// [`CoverOptions::extension_clear_range`] stand-offs (sphere tracing on the distance to
    /// the mesh).
    fn spray_hits_part(&self, tcp: &Point3, dir: &Vector3) -> bool {
        let Some(prox) = self.prox else {
            return false;
        };
        let range = self.opts.extension_clear_range * self.tool.standoff;
        let mut t = 0.0;
        while t < range {
            let d = prox.distance(&(tcp + dir * t), RAY_STEP_LIMIT);
            if d < RAY_HIT {
                return true;
            }
            t += d;
        }
        false
    }

    fn overspray(&self) -> f64 {
        self.opts
            .overspray
            .or(self.tool.end_extension)
            .unwrap_or(self.tool.tool_radius)
    }

    /// Apply the end rule at the start (`at_start`) or end of `pts`.
    fn finish_end(&self, pts: &mut Vec<SurfPoint>, kind: EndKind, at_start: bool) {
        if pts.len() < 2 {
            return;
        }
        if at_start {
            pts.reverse();
        }
        match kind {
            EndKind::Stop => {}
            EndKind::Shared => trim_end(pts, self.opts.shared_trim),
            EndKind::Outer => {
                let last = pts[pts.len() - 1];
                let prev = pts[pts.len() - 2];
                if let Some(t) = (last.p - prev.p).try_normalize(1e-15) {
                    let ext = self.overspray();
                    let step = self.opts.point_spacing.max(1e-4);
                    let k = (ext / step).ceil() as usize;
                    let up = self.opts.up;
                    for i in 1..=k {
                        let d = (i as f64 * step).min(ext);
                        let p = last.p + t * d;
                        if self.opts.floor.is_some_and(|f| p.coords.dot(&up) < f) {
                            break;
                        }
                        if self.spray_hits_part(&(p + last.n * self.tool.standoff), &-last.n) {
                            break;
                        }
                        pts.push(SurfPoint {
                            p,
                            n: last.n,
                            on_part: false,
                        });
                    }
                }
            }
        }
        if at_start {
            pts.reverse();
        }
    }

    fn to_path(&self, pts: &[SurfPoint]) -> Vec<PathPoint> {
        pts.iter()
            .map(|s| PathPoint {
                tcp: s.p + s.n * self.tool.standoff,
                dir: -s.n,
                surface: s.p,
                on_part: s.on_part,
            })
            .collect()
    }

    fn stroke(&self, line: &CutLine, frame: &PatchFrame) -> Vec<PathPoint> {
        let mut line = line.clone();
        let v = |p: &Point3| (p - frame.origin).dot(&frame.v);
        let first = line.points[0].p;
        let last = line.points[line.points.len() - 1].p;
        if v(&last) < v(&first) {
            line.points.reverse();
            if let Some(f) = &mut line.end_faces {
                f.swap(0, 1);
            }
        }
        let mut pts = resample(&line.points, self.opts.point_spacing.max(1e-4));
        if let Some([f0, f1]) = line.end_faces {
            let k0 = self.end_kind(f0, line.points[0].edge, &line.points[0].p);
            let n = line.points.len() - 1;
            let k1 = self.end_kind(f1, line.points[n].edge, &line.points[n].p);
            self.finish_end(&mut pts, k1, false);
            self.finish_end(&mut pts, k0, true);
        }
        let sigma = self
            .opts
            .aim_smoothing
            .unwrap_or(0.5 * self.tool.tool_radius);
        if sigma > 0.0 {
            smooth_aim(&mut pts, sigma);
        }
        self.to_path(&pts)
    }

    /// The raster of `patch`.
    pub fn raster(&self, patch: &Patch) -> Option<PatchRaster> {
        let across = self.seg.frame(self.mesh, patch.id)?;
        let spacing = self.tool.spacing();
        let cut = |frame: &PatchFrame| {
            let planes = plane_positions(
                self.mesh,
                &patch.faces,
                frame,
                spacing,
                self.opts.min_gradient,
            );
            slice(self.mesh, &patch.faces, &frame.u, &planes)
        };
        let pieces = |cuts: &[Vec<CutLine>]| {
            cuts.iter()
                .map(|lines| lines.iter().filter(|l| l.points.len() >= 2).count())
                .max()
                .unwrap_or(0)
        };
        let (frame, cuts) = match self.opts.stroke_direction {
            StrokeDirection::AcrossLongSide => (across, cut(&across)),
            StrokeDirection::AlongLongSide
                if across.max[0] - across.min[0]
                    < self.opts.along_min_aspect * (across.max[1] - across.min[1]) =>
            {
                (across, cut(&across))
            }
            StrokeDirection::AlongLongSide => {
                let along = along_long_side(&across);
                let c = cut(&along);
                // The segmentation makes patches sliceable across their long side; along it a
                // plane may cross the patch twice (a half ring): keep the original direction
                // there, so that zig-zag links stay short.
                if pieces(&c) <= 1 {
                    (along, c)
                } else {
                    (across, cut(&across))
                }
            }
        };
        let mut strokes = self.strokes(&cuts, &frame);
        if frame.u != across.u && !self.ruled_by_neighbours(patch) {
            // Strokes along a patch that tapers (a blade narrowing from root to tip) run off
            // its narrow end and leave the wide end's corners between the outer strokes and
            // the edges; along a patch whose side turns away (a blade's leading edge) the
            // outer stroke sprays the turned faces from one side only. Strokes across reach
            // both edges and roll over the turn. Keep the long strokes unless the film
            // estimate finds the strokes across clearly more even. The estimate leaves out the
            // film from the neighbours' strokes, which decides it on a narrow patch between
            // painted ones (a hole's wall), so those keep the long strokes.
            let across_strokes = self.strokes(&cut(&across), &across);
            if self.film_cv(patch, &strokes)
                > self.film_cv(patch, &across_strokes) + LAYOUT_CV_MARGIN
            {
                strokes = across_strokes;
            }
        }
        (!strokes.is_empty()).then_some(PatchRaster {
            patch: patch.id,
            strokes,
        })
    }

    /// The strokes of `cuts` (cut lines per plane, made with `frame`), in sweep order and, per
    /// plane, in order along `frame.v`.
    fn strokes(&self, cuts: &[Vec<CutLine>], frame: &PatchFrame) -> Vec<Vec<PathPoint>> {
        let mut strokes = Vec::new();
        for lines in cuts {
            let mut pieces: Vec<Vec<PathPoint>> = lines
                .iter()
                .filter(|l| l.points.len() >= 2)
                .map(|l| self.stroke(l, frame))
                .filter(|s| s.len() >= 2)
                .collect();
            pieces.sort_by(|a, b| {
                let va = (a[0].surface - frame.origin).dot(&frame.v);
                let vb = (b[0].surface - frame.origin).dot(&frame.v);
                va.total_cmp(&vb)
            });
            strokes.extend(pieces);
        }
        strokes
    }

    /// Whether the strokes of other patches decide the film on `patch`: it is narrower than
    /// the tool's spot (twice its area over its border length, the width of a strip, below
    /// 2·r) and shares most of its border with other painted patches (a hole's wall between a
    /// plate's top and bottom). The border: the edges of its faces whose other side is another
    /// patch, an unpainted face or nothing.
    fn ruled_by_neighbours(&self, patch: &Patch) -> bool {
        let own = Some(patch.id);
        let (mut border, mut shared) = (0.0, 0.0);
        for &f in &patch.faces {
            for e in self.topo.face_edges(f) {
                let others = || self.topo.edge_faces(e).iter().filter(move |&&g| g != f);
                if others().any(|&g| self.seg.patch_of_face[g.idx()] == own) {
                    continue;
                }
                let k = self.topo.edge(e);
                let l = (self.mesh.position(k.a) - self.mesh.position(k.b)).norm();
                border += l;
                if others().any(|&g| self.seg.patch_of_face[g.idx()].is_some()) {
                    shared += l;
                }
            }
        }
        border > 0.0
            && 2.0 * patch.area / border < 2.0 * self.tool.tool_radius
            && shared > 0.5 * border
    }

    /// The coefficient of variation of the film that `strokes` leave on the faces of `patch`
    /// (area-weighted over the face centroids), estimated with the tool's footprint at a
    /// constant aim-point speed, without occlusion and without the other patches' strokes: a
    /// way to compare two layouts of one patch, not a film prediction.
    fn film_cv(&self, patch: &Patch, strokes: &[Vec<PathPoint>]) -> f64 {
        let footprint = self
            .tool
            .footprint
            .unwrap_or_else(|| Footprint::gaussian_for_radius(self.tool.tool_radius));
        let model = SourceModel {
            footprint,
            standoff: self.tool.standoff,
            strength: 1.0,
            max_range: DEFAULT_MAX_RANGE,
        };
        let eval = SourceEval::new(&model);
        // Faces within 1.5 stand-offs along the axis (farther ones get little and are rare on
        // one patch) inside the footprint's cone.
        let reach = 1.5 * self.tool.standoff.hypot(footprint.support_radius());
        let faces: Vec<(Point3, Vector3, f64)> = patch
            .faces
            .iter()
            .filter_map(|&f| {
                let n = self.mesh.face_normal(f)?;
                Some((self.mesh.face_centroid(f), n, self.mesh.face_area(f)))
            })
            .collect();
        let grid = PointGrid::new(faces.iter().map(|f| f.0), reach);
        let mut film = vec![0.0; faces.len()];
        for s in strokes {
            for (i, p) in s.iter().enumerate() {
                let (prev, next) = (&s[i.saturating_sub(1)], &s[(i + 1).min(s.len() - 1)]);
                // The motion keeps the aim point at the process speed: the time at a point is
                // its share of the surface length.
                let step = 0.5 * (next.surface - prev.surface).norm();
                let Some(along) = (next.tcp - prev.tcp).try_normalize(1e-12) else {
                    continue;
                };
                let Some(across) = p.dir.cross(&along).try_normalize(1e-12) else {
                    continue;
                };
                let g = GunState {
                    pos: p.tcp,
                    dir: p.dir,
                    across,
                    along: p.dir.cross(&across),
                };
                grid.visit(&p.tcp, reach, |k| {
                    let (q, n, _) = &faces[k];
                    film[k] += step * eval.rate(&g, q, n);
                });
            }
        }
        let area: f64 = faces.iter().map(|f| f.2).sum();
        let mean = faces.iter().zip(&film).map(|(f, t)| f.2 * t).sum::<f64>() / area;
        if mean.is_nan() || mean <= 0.0 {
            return f64::INFINITY;
        }
        let var = faces
            .iter()
            .zip(&film)
            .map(|(f, t)| f.2 * (t - mean).powi(2))
            .sum::<f64>()
            / area;
        var.sqrt() / mean
    }
}

/// The strokes across a patch replace the strokes along it when their film estimate's
/// coefficient of variation is lower by more than this (a fraction): the long strokes have
/// fewer turns, so they keep a small advantage.
const LAYOUT_CV_MARGIN: f64 = 0.01;

/// The frame turned a quarter about `w` so that the cutting planes are perpendicular to the
/// shorter side: `u' = v`, `v' = −u` (still `v' = w × u'`).
fn along_long_side(f: &PatchFrame) -> PatchFrame {
    PatchFrame {
        origin: f.origin,
        u: f.v,
        v: -f.u,
        w: f.w,
        min: [f.min[1], -f.max[0], f.min[2]],
        max: [f.max[1], -f.min[0], f.max[2]],
    }
}

/// Gaussian smoothing of the normals along the stroke (standard deviation `sigma` of arc
/// length, window ±3σ cut at the stroke ends).
fn smooth_aim(pts: &mut [SurfPoint], sigma: f64) {
    if pts.len() < 3 {
        return;
    }
    let mut s = vec![0.0; pts.len()];
    for i in 1..pts.len() {
        s[i] = s[i - 1] + (pts[i].p - pts[i - 1].p).norm();
    }
    let ns: Vec<Vector3> = pts.iter().map(|p| p.n).collect();
    let inv = 1.0 / (2.0 * sigma * sigma);
    let mut lo = 0;
    for (i, p) in pts.iter_mut().enumerate() {
        while s[i] - s[lo] > 3.0 * sigma {
            lo += 1;
        }
        let mut sum = Vector3::zeros();
        for j in lo..ns.len() {
            let d = s[j] - s[i];
            if d > 3.0 * sigma {
                break;
            }
            sum += ns[j] * (-d * d * inv).exp();
        }
        p.n = sum.try_normalize(1e-12).unwrap_or(ns[i]);
    }
}

/// Remove `length` from the end of `pts`, keeping at least a short piece around the middle.
fn trim_end(pts: &mut Vec<SurfPoint>, length: f64) {
    if length <= 0.0 || pts.len() < 2 {
        return;
    }
    let total: f64 = pts.windows(2).map(|w| (w[1].p - w[0].p).norm()).sum();
    let keep = (total - length).max(0.5 * total);
    let mut acc = 0.0;
    for i in 1..pts.len() {
        let l = (pts[i].p - pts[i - 1].p).norm();
        if acc + l >= keep {
            let t = if l > 0.0 { (keep - acc) / l } else { 0.0 };
            let (a, b) = (pts[i - 1], pts[i]);
            pts.truncate(i);
            pts.push(SurfPoint {
                p: a.p + (b.p - a.p) * t,
                n: (a.n * (1.0 - t) + b.n * t)
                    .try_normalize(1e-12)
                    .unwrap_or(a.n),
                on_part: true,
            });
            return;
        }
        acc += l;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]

    use rosi_core::Warnings;
    use rosi_segment::{segment, SegmentOptions};
    use rosi_shapes::{generate, ShapeKind, ShapeOptions};

    use crate::{rasters, CoverOptions, StrokeDirection, ToolParams};

    fn demonstrator_rasters(opts: &CoverOptions) -> Vec<crate::PatchRaster> {
        let mesh = generate(
            ShapeKind::Demonstrator,
            &ShapeOptions::default().with_target_triangles(4_000),
        );
        let seg = segment(&mesh, &SegmentOptions::default(), &mut Warnings::new());
        let tool = ToolParams::from_task(&rosi_cell::Project::default().tasks[0]);
        let floor = mesh.bounding_box().map(|b| b.min.z);
        rasters(&mesh, &seg, &tool, &opts.clone().with_floor(floor))
    }

    /// The side band of the disc (35 mm high, normals horizontal): the patches whose strokes
    /// aim horizontally.
    fn side_bands(r: &[crate::PatchRaster]) -> Vec<&crate::PatchRaster> {
        r.iter()
            .filter(|p| p.strokes.iter().flatten().all(|q| q.dir.z.abs() < 0.2))
            .collect()
    }

    #[test]
    fn the_disc_side_band_gets_strokes_around_it() {
        // Along the band: one stroke around each half instead of one every 50 mm across it.
        let along = demonstrator_rasters(&CoverOptions::default());
        let bands = side_bands(&along);
        assert_eq!(bands.len(), 2);
        for b in &bands {
            assert_eq!(b.strokes.len(), 1, "{:?}", b.patch);
        }
        let across = demonstrator_rasters(&CoverOptions {
            stroke_direction: StrokeDirection::AcrossLongSide,
            ..CoverOptions::default()
        });
        for b in side_bands(&across) {
            assert!(b.strokes.len() > 10, "{:?}", b.patch);
        }
    }

    #[test]
    fn extensions_stop_where_the_spray_would_land_on_the_part() {
        // Strokes across the side band run up past its top edge; extended straight up they
        // would spray horizontally onto the dome. With the check, no extension point of a
        // horizontally aiming stroke rises more than a point spacing above the disc top
        // (z = 35 mm); without it they rise a tool radius (50 mm) above the band's top edge.
        let opts = CoverOptions {
            stroke_direction: StrokeDirection::AcrossLongSide,
            ..CoverOptions::default()
        };
        let top = |o: &CoverOptions| {
            side_bands(&demonstrator_rasters(o))
                .iter()
                .flat_map(|b| b.strokes.iter().flatten())
                .filter(|q| !q.on_part)
                .map(|q| q.surface.z)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let checked = top(&opts);
        assert!(checked < 0.035 + 0.011, "{checked}");
        let unchecked = top(&CoverOptions {
            extension_clear_range: 0.0,
            ..opts
        });
        assert!(unchecked > 0.07, "{unchecked}");
    }

    fn angle(a: &rosi_core::math::Vector3, b: &rosi_core::math::Vector3) -> f64 {
        a.cross(b).norm().atan2(a.dot(b))
    }

    fn turn_rate(pts: &[super::SurfPoint]) -> f64 {
        pts.windows(2)
            .map(|w| angle(&w[0].n, &w[1].n) / (w[1].p - w[0].p).norm())
            .fold(0.0, f64::max)
    }

    /// A stroke over a 5 mm rounded edge from a top face down a side face, 1 mm steps.
    fn over_an_edge() -> Vec<super::SurfPoint> {
        use rosi_core::math::{Point3, Vector3};
        let f = 0.005;
        let mut pts = Vec::new();
        let mut push = |p: Point3, n: Vector3| {
            pts.push(super::SurfPoint {
                p,
                n,
                on_part: true,
            });
        };
        for i in 0..=100 {
            push(
                Point3::new(-0.1 + 0.001 * f64::from(i), 0.0, 0.0),
                Vector3::z(),
            );
        }
        for i in 1..8 {
            let a = std::f64::consts::FRAC_PI_2 * f64::from(i) / 8.0;
            let n = Vector3::new(a.sin(), 0.0, a.cos());
            push(Point3::new(0.0, 0.0, -f) + n * f, n);
        }
        for i in 0..=100 {
            push(Point3::new(f, 0.0, -f - 0.001 * f64::from(i)), Vector3::x());
        }
        pts
    }

    #[test]
    fn the_aim_rolls_over_a_sharp_bend_and_follows_the_faces_away_from_it() {
        let raw = over_an_edge();
        let mut pts = raw.clone();
        super::smooth_aim(&mut pts, 0.025);
        // The raw normal turns 90° within 8 mm (over 190 rad/m). The mean of two directions
        // 90° apart turns twice as fast as their weights move where they are even, so the aim
        // turns at most 2 / (σ √(2π)) = 32 rad/m (the slope of a Gaussian step).
        assert!(turn_rate(&raw) > 150.0, "{}", turn_rate(&raw));
        assert!(turn_rate(&pts) < 33.0, "{}", turn_rate(&pts));
        // Beyond 3σ of the bend the aim is the face normal.
        for (a, b) in raw.iter().zip(&pts) {
            if a.p.x < -0.08 || a.p.z < -0.085 {
                assert!(angle(&a.n, &b.n) < 1e-9, "{:?} {:?}", a.p, b.n);
            }
        }
        // Halfway round the bend the gun aims at about 45°.
        let mid = pts[104].n;
        assert!((mid.x - mid.z).abs() < 0.1, "{mid:?}");
    }

    #[test]
    fn the_aim_stays_the_normal_on_an_evenly_curved_stroke() {
        use rosi_core::math::{Point3, Vector3};
        // Half a ring of radius 60 mm (a hole wall seen from inside: 17 rad/m), 2 mm steps.
        let r = 0.06;
        let raw: Vec<super::SurfPoint> = (0..=94)
            .map(|i| {
                let a = f64::from(i) * 0.002 / r;
                let n = Vector3::new(-a.cos(), -a.sin(), 0.0);
                super::SurfPoint {
                    p: Point3::origin() - n * r,
                    n,
                    on_part: true,
                }
            })
            .collect();
        let mut pts = raw.clone();
        super::smooth_aim(&mut pts, 0.025);
        for (i, (a, b)) in raw.iter().zip(&pts).enumerate() {
            if (38..=56).contains(&i) {
                assert!(angle(&a.n, &b.n) < 1e-9, "{i}: {:?} {:?}", a.n, b.n);
            }
        }
    }
}
