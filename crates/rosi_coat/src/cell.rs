//! The coating stage of a whole cell: every task's trajectory simulated on the world-frame part
//! (spray tasks give film, dry tasks a heat dose), the metrics, and their report form.

use rosi_cell::{Process, Project};
use rosi_core::mesh::TriMesh;
use rosi_core::path::Trajectory;
use serde::{Deserialize, Serialize};

use crate::metrics::{
    coating_metrics, drying_metrics, paintable_selected, CoatingMetrics, DryingMetrics,
    MetricsOptions, Region,
};
use crate::model::{Dryer, SprayGun};
use crate::simulate::{simulate, Field, Scene, SimulationOptions, SurfaceSamples};
use crate::tune::{tune_raster, RasterTuneOptions, RasterTuning};
use crate::CoatError;

/// Options of [`simulate_cell`].
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct CellCoatingOptions {
    /// Simulation resolution and occlusion.
    pub simulation: SimulationOptions,
    /// Metrics (the spray target defaults to each task's nominal film, see [`simulate_cell`]).
    pub metrics: MetricsOptions,
    /// The raster tuning reported per spray task.
    pub tune: RasterTuneOptions,
}

/// What one task left on the part.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskCoating {
    /// RAPID task.
    pub task: String,
    /// Spray or dry.
    pub process: Process,
    /// The accumulated field per sample (film m, or dose J/m²).
    pub field: Field,
    /// Its area-weighted mean per face.
    pub face_values: Vec<f64>,
    /// Spray tasks: film metrics.
    pub film: Option<CoatingMetrics>,
    /// Spray tasks: the target film (nominal film of the task's speed and spacing), m.
    pub target: Option<f64>,
    /// Spray tasks: the raster tuning for the task's gun.
    pub tuning: Option<RasterTuning>,
    /// Dry tasks: drying metrics against the summed film of the spray tasks.
    pub drying: Option<DryingMetrics>,
}

/// The coating of the cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellCoating {
    /// The evaluation points.
    pub samples: SurfaceSamples,
    /// Paintable faces.
    pub paintable: Vec<bool>,
    /// Per enabled task with a trajectory, in project order.
    pub tasks: Vec<TaskCoating>,
}

/// Simulate every enabled task of `project` whose trajectory is in `trajectories` (matched by
/// task name) on the world-frame `world`: spray tasks with [`SprayGun::for_task`], dry tasks
/// with [`Dryer::for_task`]. Spray metrics use the task's nominal film as target unless
/// `opts.metrics.target` is set: [`SprayGun::nominal_film`] at its speed and the stroke spacing
/// its paths use (the plain rule `2r − overlap`), i.e. the film of an endless raster on a plane,
/// flow · solids · deposition efficiency / (speed · spacing) — what the paths deliver where the
/// aim point moves at the process speed and neighbouring strokes overlap as planned (the
/// strokes over curved surfaces are timed for that). Drying metrics judge the dose against the
/// summed film.
///
/// # Errors
/// [`CoatError::Invalid`] for invalid parameters or trajectories (naming the task).
pub fn simulate_cell(
    project: &Project,
    world: &TriMesh,
    trajectories: &[Trajectory],
    opts: &CellCoatingOptions,
) -> Result<CellCoating, CoatError> {
    let tasks: Vec<_> = project
        .tasks
        .iter()
        .filter(|t| t.enabled)
        .filter_map(|t| {
            trajectories
                .iter()
                .find(|tr| tr.task == t.task)
                .map(|tr| (t, tr))
        })
        .collect();
    let scale = tasks
        .iter()
        .map(|(t, _)| match t.process {
            Process::Spray => SprayGun::for_task(t).footprint.scale(),
            Process::Dry => Dryer::for_task(t).footprint.scale(),
        })
        .fold(f64::INFINITY, f64::min);
    let scale = if scale.is_finite() { scale } else { 0.025 };
    let scene = Scene::new(world, scale, &opts.simulation);
    let paintable = paintable_selected(world, &project.workpiece, opts.metrics.down_cutoff);
    let mut out = Vec::new();
    let mut film_sum = vec![0.0; world.face_count()];
    let mut film_threshold = f64::INFINITY;
    for (t, tr) in tasks.iter().filter(|(t, _)| t.process == Process::Spray) {
        let gun = SprayGun::for_task(t);
        let field = simulate(&scene, &gun.source(), &[tr], &opts.simulation)
            .map_err(|e| CoatError::Invalid(format!("task {}: {e}", t.task)))?;
        let target = gun.nominal_film(t.speed, t.stroke_spacing());
        let m = coating_metrics(
            world,
            &scene.samples,
            &field,
            &paintable,
            gun.solids_rate() * field.on_time,
            &MetricsOptions {
                target: opts.metrics.target.or(Some(target)),
                ..opts.metrics
            },
        );
        film_threshold = film_threshold.min(m.film.threshold);
        let fv = field.face_values(&scene.samples);
        for (s, v) in film_sum.iter_mut().zip(&fv) {
            if v.is_finite() {
                *s += v;
            }
        }
        let tuning = tune_raster(&gun.footprint, t.stroke_spacing(), &opts.tune).ok();
        out.push(TaskCoating {
            task: t.task.clone(),
            process: t.process,
            field,
            face_values: fv,
            film: Some(m),
            target: Some(target),
            tuning,
            drying: None,
        });
    }
    for (t, tr) in tasks.iter().filter(|(t, _)| t.process == Process::Dry) {
        let dryer = Dryer::for_task(t);
        let field = simulate(&scene, &dryer.source(), &[tr], &opts.simulation)
            .map_err(|e| CoatError::Invalid(format!("task {}: {e}", t.task)))?;
        let d = drying_metrics(
            world,
            &scene.samples,
            &field,
            &film_sum,
            if film_threshold.is_finite() {
                film_threshold
            } else {
                f64::INFINITY
            },
            &paintable,
            &MetricsOptions {
                target: None,
                ..opts.metrics
            },
        );
        let fv = field.face_values(&scene.samples);
        out.push(TaskCoating {
            task: t.task.clone(),
            process: t.process,
            field,
            face_values: fv,
            film: None,
            target: None,
            tuning: None,
            drying: Some(d),
        });
    }
    // Project order.
    out.sort_by_key(|tc| {
        project
            .tasks
            .iter()
            .position(|t| t.task == tc.task)
            .unwrap_or(usize::MAX)
    });
    Ok(CellCoating {
        samples: scene.samples,
        paintable,
        tasks: out,
    })
}

fn r(v: f64, d: i32) -> f64 {
    let f = 10f64.powi(d);
    if v.is_finite() {
        // + 0.0: an empty sum's −0.0 (no under-coated regions) reads 0.0 in the report.
        (v * f).round() / f + 0.0
    } else {
        0.0
    }
}

/// An under-coated (or undried) region in report units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionFigures {
    /// Area, cm².
    pub area_cm2: f64,
    /// Faces.
    pub faces: usize,
    /// The patch holding most of it.
    pub patch: Option<u32>,
    /// Centroid, world frame, mm.
    pub centroid_mm: [f64; 3],
}

impl RegionFigures {
    fn from_region(g: &Region) -> Self {
        Self {
            area_cm2: r(g.area * 1e4, 3),
            faces: g.faces,
            patch: g.patch.map(|p| p.0),
            centroid_mm: g.centroid.map(|v| r(v * 1e3, 2)),
        }
    }
}

/// Raster tuning in report units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RasterFigures {
    /// Plate width judged on, mm.
    pub plate_width_mm: f64,
    /// Plain rule: spacing (mm), strokes, CV (%).
    pub plain_spacing_mm: f64,
    /// Plain rule stroke count.
    pub plain_strokes: usize,
    /// Plain rule CV across the plate, %.
    pub plain_cv_percent: f64,
    /// Original rule (trimmed r/2 inside the border) CV, %.
    pub original_cv_percent: f64,
    /// Optimised spacing, mm.
    pub optimised_spacing_mm: f64,
    /// Optimised outer strokes beyond the edges, mm.
    pub optimised_edge_offset_mm: f64,
    /// Optimised stroke count.
    pub optimised_strokes: usize,
    /// Optimised CV, %.
    pub optimised_cv_percent: f64,
    /// Stroke extension past outer edges along the strokes, mm.
    pub end_extension_mm: f64,
}

/// Film figures of a spray task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FilmFigures {
    /// Target (nominal) film, µm.
    pub target_um: f64,
    /// Area-weighted mean, µm.
    pub mean_um: f64,
    /// Coefficient of variation, %.
    pub cv_percent: f64,
    /// Minimum, µm.
    pub min_um: f64,
    /// 5th percentile, µm.
    pub p5_um: f64,
    /// Median, µm.
    pub median_um: f64,
    /// 95th percentile, µm.
    pub p95_um: f64,
    /// Maximum, µm.
    pub max_um: f64,
    /// Area share with at least the coverage threshold, %.
    pub coverage_percent: f64,
    /// The coverage threshold (50 % of the target), µm.
    pub coverage_threshold_um: f64,
    /// Solids on the part / solids sprayed, %.
    pub transfer_efficiency_percent: f64,
    /// Under-coated area, cm².
    pub under_coated_area_cm2: f64,
    /// Under-coated regions.
    pub under_coated_regions: usize,
    /// The largest of them.
    pub under_coated: Vec<RegionFigures>,
    /// Raster spacing tuning for this gun.
    pub raster: Option<RasterFigures>,
}

/// Drying figures of a dry task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DryingFigures {
    /// Mean heat dose, kJ/m².
    pub dose_mean_kj_m2: f64,
    /// CV of the dose, %.
    pub dose_cv_percent: f64,
    /// Dose threshold (50 % of the median), kJ/m².
    pub dose_threshold_kj_m2: f64,
    /// Paintable area share with at least the threshold, %.
    pub dried_percent: f64,
    /// Sprayed area share with at least the threshold, %.
    pub dried_percent_of_sprayed: f64,
    /// Sprayed but not dried, cm².
    pub sprayed_not_dried_area_cm2: f64,
    /// Number of such regions.
    pub sprayed_not_dried_regions: usize,
    /// The largest of them.
    pub sprayed_not_dried: Vec<RegionFigures>,
}

/// The `coating` entry of one task in `report.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoatingFigures {
    /// RAPID task.
    pub task: String,
    /// `spray` or `dry`.
    pub process: String,
    /// Surface samples.
    pub samples: usize,
    /// Time sub-steps simulated.
    pub substeps: usize,
    /// Seconds with the tool on.
    pub tool_on_s: f64,
    /// Paintable area, cm².
    pub paintable_area_cm2: f64,
    /// Spray tasks.
    pub film: Option<FilmFigures>,
    /// Dry tasks.
    pub drying: Option<DryingFigures>,
}

impl CoatingFigures {
    /// The report form of `tc` (rounded, deterministic).
    #[must_use]
    pub fn from_task(tc: &TaskCoating, samples: usize) -> Self {
        let film = tc.film.as_ref().map(|m| {
            let um = |v: f64| r(v * 1e6, 3);
            FilmFigures {
                target_um: um(tc.target.unwrap_or(m.film.reference)),
                mean_um: um(m.film.mean),
                cv_percent: r(100.0 * m.film.cv, 3),
                min_um: um(m.film.min),
                p5_um: um(m.film.p5),
                median_um: um(m.film.median),
                p95_um: um(m.film.p95),
                max_um: um(m.film.max),
                coverage_percent: r(100.0 * m.film.coverage, 3),
                coverage_threshold_um: um(m.film.threshold),
                transfer_efficiency_percent: r(100.0 * m.transfer_efficiency, 3),
                under_coated_area_cm2: r(m.under_coated_area * 1e4, 3),
                under_coated_regions: m.under_coated_count,
                under_coated: m
                    .under_coated
                    .iter()
                    .map(RegionFigures::from_region)
                    .collect(),
                raster: tc.tuning.map(|t| RasterFigures {
                    plate_width_mm: r(t.plate_width * 1e3, 3),
                    plain_spacing_mm: r(t.plain.spacing * 1e3, 3),
                    plain_strokes: t.plain.strokes,
                    plain_cv_percent: r(100.0 * t.plain.cv, 3),
                    original_cv_percent: r(100.0 * t.original.cv, 3),
                    optimised_spacing_mm: r(t.optimised.spacing * 1e3, 3),
                    optimised_edge_offset_mm: r(t.optimised.edge_offset * 1e3, 3),
                    optimised_strokes: t.optimised.strokes,
                    optimised_cv_percent: r(100.0 * t.optimised.cv, 3),
                    end_extension_mm: r(t.end_extension * 1e3, 3),
                }),
            }
        });
        let drying = tc.drying.as_ref().map(|d| DryingFigures {
            dose_mean_kj_m2: r(d.dose.mean * 1e-3, 3),
            dose_cv_percent: r(100.0 * d.dose.cv, 3),
            dose_threshold_kj_m2: r(d.dose.threshold * 1e-3, 3),
            dried_percent: r(100.0 * d.dose.coverage, 3),
            dried_percent_of_sprayed: r(100.0 * d.dried_fraction_of_sprayed, 3),
            sprayed_not_dried_area_cm2: r(d.sprayed_not_dried_area * 1e4, 3),
            sprayed_not_dried_regions: d.sprayed_not_dried_count,
            sprayed_not_dried: d
                .sprayed_not_dried
                .iter()
                .map(RegionFigures::from_region)
                .collect(),
        });
        let area = tc
            .film
            .as_ref()
            .map(|m| m.film.area)
            .or_else(|| tc.drying.as_ref().map(|d| d.dose.area))
            .unwrap_or(0.0);
        Self {
            task: tc.task.clone(),
            process: tc.process.as_str().to_owned(),
            samples,
            substeps: tc.field.substeps,
            tool_on_s: r(tc.field.on_time, 3),
            paintable_area_cm2: r(area * 1e4, 3),
            film,
            drying,
        }
    }
}

impl CellCoating {
    /// The `coating` entries of `report.json`, one per simulated task.
    #[must_use]
    pub fn figures(&self) -> Vec<CoatingFigures> {
        self.tasks
            .iter()
            .map(|t| CoatingFigures::from_task(t, self.samples.len()))
            .collect()
    }

    /// The summed film of the spray tasks per face, µm (NaN on faces that are not paintable):
    /// for [`crate::histogram_svg`] and the report's colour maps.
    #[must_use]
    pub fn film_faces_um(&self) -> Vec<f64> {
        let n = self.paintable.len();
        let mut v = vec![0.0; n];
        for t in self.tasks.iter().filter(|t| t.process == Process::Spray) {
            for (s, x) in v.iter_mut().zip(&t.face_values) {
                *s += x * 1e6;
            }
        }
        for (s, p) in v.iter_mut().zip(&self.paintable) {
            if !p {
                *s = f64::NAN;
            }
        }
        v
    }

    /// The summed film per sample, µm, with the sample areas (paintable samples only): the
    /// data of the thickness histogram.
    #[must_use]
    pub fn film_samples_um(&self) -> (Vec<f64>, Vec<f64>) {
        let mut vals = Vec::new();
        let mut areas = Vec::new();
        for i in 0..self.samples.len() {
            if !self.paintable[self.samples.faces[i].idx()] {
                continue;
            }
            let v: f64 = self
                .tasks
                .iter()
                .filter(|t| t.process == Process::Spray)
                .map(|t| t.field.values[i])
                .sum();
            vals.push(v * 1e6);
            areas.push(self.samples.areas[i]);
        }
        (vals, areas)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn report_figures_of_an_empty_sum_are_plus_zero() {
        // Regression: the demo's report said "under_coated_area_cm2": -0.0.
        let empty: f64 = std::iter::empty::<f64>().sum();
        assert!(empty.is_sign_negative());
        assert!(super::r(empty, 3).is_sign_positive());
        assert_eq!(super::r(1.23456, 3), 1.235);
    }
}
