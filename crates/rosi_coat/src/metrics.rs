//! Coating quality over the paintable surface: coverage, mean, CV, percentiles, transfer
//! efficiency, under-coated regions; drying coverage and sprayed-but-not-dried area.

use rosi_core::ids::{FaceId, PatchId};
use rosi_core::mesh::{Topology, TriMesh};
use serde::{Deserialize, Serialize};

use crate::simulate::{Field, SurfaceSamples};

/// Options of [`coating_metrics`] and [`drying_metrics`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricsOptions {
    /// The target value (film thickness in m, or dose in J/m²); `None` (default): the
    /// area-weighted median over the paintable surface. CV is taken about the mean.
    pub target: Option<f64>,
    /// A point counts as covered with at least this fraction of the target (default 0.5).
    pub coverage_fraction: f64,
    /// Faces whose unit normal has z ≤ −`down_cutoff` face the holder and are not paintable
    /// (default 0.5, as the reach check).
    pub down_cutoff: f64,
    /// At most this many under-coated regions are listed, largest first (default 20; the count
    /// and area cover all).
    pub max_regions: usize,
}

impl Default for MetricsOptions {
    fn default() -> Self {
        Self {
            target: None,
            coverage_fraction: 0.5,
            down_cutoff: 0.5,
            max_regions: 20,
        }
    }
}

/// The paintable faces of a world-frame part: all but those facing down onto the holder
/// (normal z ≤ −`down_cutoff`) and degenerate ones.
#[must_use]
pub fn paintable_faces(mesh: &TriMesh, down_cutoff: f64) -> Vec<bool> {
    mesh.face_ids()
        .map(|f| mesh.face_normal(f).is_some_and(|n| n.z > -down_cutoff))
        .collect()
}

/// [`paintable_faces`] without the CAD faces the workpiece's selection leaves out
/// ([`rosi_cell::Workpiece::only_cad_faces`], [`rosi_cell::Workpiece::skip_cad_faces`]; applied
/// when the mesh carries CAD face ids).
#[must_use]
pub fn paintable_selected(
    mesh: &TriMesh,
    workpiece: &rosi_cell::Workpiece,
    down_cutoff: f64,
) -> Vec<bool> {
    let mut p = paintable_faces(mesh, down_cutoff);
    let ids = |v: &[u32]| {
        v.iter()
            .map(|&i| rosi_core::CadFaceId(i))
            .collect::<Vec<_>>()
    };
    let only = workpiece.only_cad_faces.as_deref().map(ids);
    if let Some(keep) = mesh.cad_selection(only.as_deref(), &ids(&workpiece.skip_cad_faces)) {
        for (p, k) in p.iter_mut().zip(keep) {
            *p &= k;
        }
    }
    p
}

/// Area-weighted statistics of a field over the paintable surface.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct FieldStats {
    /// Paintable area, m².
    pub area: f64,
    /// Area-weighted mean.
    pub mean: f64,
    /// Coefficient of variation σ/μ (fraction, not %).
    pub cv: f64,
    /// Minimum.
    pub min: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Maximum.
    pub max: f64,
    /// The reference the coverage threshold is a fraction of: the target, or the median.
    pub reference: f64,
    /// The coverage threshold (`coverage_fraction · reference`).
    pub threshold: f64,
    /// Area fraction with at least the threshold (0–1).
    pub coverage: f64,
}

impl FieldStats {
    /// Statistics of `values` over the samples whose face is in `paintable`.
    #[must_use]
    pub fn compute(
        values: &[f64],
        samples: &SurfaceSamples,
        paintable: &[bool],
        opts: &MetricsOptions,
    ) -> Self {
        let mut vw: Vec<(f64, f64)> = (0..samples.len())
            .filter(|&i| {
                paintable
                    .get(samples.faces[i].idx())
                    .copied()
                    .unwrap_or(false)
            })
            .map(|i| (values[i], samples.areas[i]))
            .filter(|(v, a)| v.is_finite() && *a > 0.0)
            .collect();
        let area: f64 = vw.iter().map(|x| x.1).sum();
        if vw.is_empty() || area <= 0.0 {
            return Self::default();
        }
        vw.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mean = vw.iter().map(|(v, a)| v * a).sum::<f64>() / area;
        let var = vw.iter().map(|(v, a)| a * (v - mean).powi(2)).sum::<f64>() / area;
        let quantile = |q: f64| {
            let goal = q * area;
            let mut acc = 0.0;
            for (v, a) in &vw {
                acc += a;
                if acc >= goal {
                    return *v;
                }
            }
            vw[vw.len() - 1].0
        };
        let median = quantile(0.5);
        let reference = opts.target.unwrap_or(median);
        let threshold = opts.coverage_fraction * reference;
        let covered: f64 = vw
            .iter()
            .filter(|(v, _)| *v >= threshold)
            .map(|x| x.1)
            .sum();
        Self {
            area,
            mean,
            cv: if mean > 0.0 { var.sqrt() / mean } else { 0.0 },
            min: vw[0].0,
            p5: quantile(0.05),
            median,
            p95: quantile(0.95),
            max: vw[vw.len() - 1].0,
            reference,
            threshold,
            coverage: covered / area,
        }
    }
}

/// A connected set of paintable faces below the threshold.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Area, m².
    pub area: f64,
    /// Number of faces.
    pub faces: usize,
    /// The patch holding most of its area (when the mesh has patches).
    pub patch: Option<PatchId>,
    /// Area-weighted centroid, world frame, metres.
    pub centroid: [f64; 3],
    /// Lowest face value in the region.
    pub min_value: f64,
    /// Its lowest-numbered face.
    pub first_face: FaceId,
}

/// Connected components (over edge adjacency) of the faces with `mask` set, largest area first.
#[must_use]
pub fn regions(mesh: &TriMesh, mask: &[bool], face_values: &[f64]) -> Vec<Region> {
    let topo = Topology::build(mesh);
    let n = mesh.face_count();
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    for f0 in 0..n {
        if seen[f0] || !mask.get(f0).copied().unwrap_or(false) {
            continue;
        }
        let mut stack = vec![f0];
        seen[f0] = true;
        let mut faces = Vec::new();
        while let Some(f) = stack.pop() {
            faces.push(f);
            for g in topo.neighbors(FaceId::from_idx(f)).into_iter().flatten() {
                let g = g.idx();
                if !seen[g] && mask.get(g).copied().unwrap_or(false) {
                    seen[g] = true;
                    stack.push(g);
                }
            }
        }
        faces.sort_unstable();
        let mut area = 0.0;
        let mut c = [0.0; 3];
        let mut min_value = f64::INFINITY;
        let mut by_patch: std::collections::BTreeMap<PatchId, f64> = Default::default();
        for &f in &faces {
            let id = FaceId::from_idx(f);
            let a = mesh.face_area(id);
            let p = mesh.face_centroid(id);
            area += a;
            for k in 0..3 {
                c[k] += a * p[k];
            }
            min_value = min_value.min(face_values.get(f).copied().unwrap_or(f64::NAN));
            if let Some(ps) = mesh.patches() {
                *by_patch.entry(ps[f]).or_default() += a;
            }
        }
        if area > 0.0 {
            for v in &mut c {
                *v /= area;
            }
        }
        let patch = by_patch
            .iter()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(a.0)))
            .map(|(p, _)| *p);
        out.push(Region {
            area,
            faces: faces.len(),
            patch,
            centroid: c,
            min_value,
            first_face: FaceId::from_idx(faces[0]),
        });
    }
    out.sort_by(|a, b| {
        b.area
            .total_cmp(&a.area)
            .then(a.first_face.cmp(&b.first_face))
    });
    out
}

/// The coating figures of one spray task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoatingMetrics {
    /// Film thickness statistics (metres).
    pub film: FieldStats,
    /// Solids landed on the part / solids sprayed (0–1).
    pub transfer_efficiency: f64,
    /// Total paintable area below the coverage threshold (per face), m².
    pub under_coated_area: f64,
    /// Number of under-coated regions.
    pub under_coated_count: usize,
    /// The largest under-coated regions (at most `max_regions`).
    pub under_coated: Vec<Region>,
}

/// Coating metrics of a spray field. `solids_sprayed` is the dry-film volume that left the gun
/// (m³; [`crate::SprayGun::solids_rate`] × on-time) for the transfer efficiency.
#[must_use]
pub fn coating_metrics(
    mesh: &TriMesh,
    samples: &SurfaceSamples,
    field: &Field,
    paintable: &[bool],
    solids_sprayed: f64,
    opts: &MetricsOptions,
) -> CoatingMetrics {
    let film = FieldStats::compute(&field.values, samples, paintable, opts);
    let fv = field.face_values(samples);
    let under: Vec<bool> = fv
        .iter()
        .enumerate()
        .map(|(f, v)| {
            paintable.get(f).copied().unwrap_or(false) && v.is_finite() && *v < film.threshold
        })
        .collect();
    let mut reg = regions(mesh, &under, &fv);
    let under_coated_area = reg.iter().map(|r| r.area).sum();
    let under_coated_count = reg.len();
    reg.truncate(opts.max_regions);
    CoatingMetrics {
        film,
        transfer_efficiency: if solids_sprayed > 0.0 {
            field.landed / solids_sprayed
        } else {
            0.0
        },
        under_coated_area,
        under_coated_count,
        under_coated: reg,
    }
}

/// The drying figures of one dryer task against the film it must dry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DryingMetrics {
    /// Heat dose statistics (J/m²).
    pub dose: FieldStats,
    /// Share of the sprayed area (film at or above its coverage threshold) that got at least the
    /// dose threshold (0–1).
    pub dried_fraction_of_sprayed: f64,
    /// Sprayed area with less than the dose threshold, m².
    pub sprayed_not_dried_area: f64,
    /// Number of such regions.
    pub sprayed_not_dried_count: usize,
    /// The largest of them.
    pub sprayed_not_dried: Vec<Region>,
}

/// Drying metrics: `dose` against the sprayed surface (`film` faces at or above
/// `film_threshold`). The dose threshold is `opts.coverage_fraction` of `opts.target` or of the
/// median dose.
#[must_use]
pub fn drying_metrics(
    mesh: &TriMesh,
    samples: &SurfaceSamples,
    dose: &Field,
    film_face_values: &[f64],
    film_threshold: f64,
    paintable: &[bool],
    opts: &MetricsOptions,
) -> DryingMetrics {
    let stats = FieldStats::compute(&dose.values, samples, paintable, opts);
    let dv = dose.face_values(samples);
    let mut sprayed_area = 0.0;
    let mut missed_area = 0.0;
    let mut missed = vec![false; mesh.face_count()];
    for f in mesh.face_ids() {
        let i = f.idx();
        let sprayed = paintable.get(i).copied().unwrap_or(false)
            && film_face_values
                .get(i)
                .is_some_and(|v| *v >= film_threshold);
        if !sprayed {
            continue;
        }
        let a = mesh.face_area(f);
        sprayed_area += a;
        if dv[i].is_nan() || dv[i] < stats.threshold {
            missed[i] = true;
            missed_area += a;
        }
    }
    let mut reg = regions(mesh, &missed, &dv);
    let count = reg.len();
    reg.truncate(opts.max_regions);
    DryingMetrics {
        dose: stats,
        dried_fraction_of_sprayed: if sprayed_area > 0.0 {
            1.0 - missed_area / sprayed_area
        } else {
            0.0
        },
        sprayed_not_dried_area: missed_area,
        sprayed_not_dried_count: count,
        sprayed_not_dried: reg,
    }
}
