//! Closing the loop: the raster spacing and edge extension that minimise the film's CV for a gun
//! on a plane, against the plain rule `2r − overlap`.
//!
//! The model: a plate of width `W` sprayed by `n` long parallel strokes, the outer ones
//! `edge_offset` beyond the plate's edges (negative: inside), evenly spaced
//! `s = (W + 2·edge_offset)/(n − 1)`. Far from the stroke ends the film across the plate is the
//! sum of the footprint's cross profiles ([`Footprint::cross_profile`]); its CV over `[0, W]` is
//! the objective. With the stroke count capped at the plain rule's (no extra strokes, so no
//! extra cycle time), the search is one-dimensional per count: over the edge offset, i.e. over
//! the spacing. Stroke *ends* are handled by [`RasterTuning::end_extension`]: how far strokes
//! must run past an outer edge along their direction so that the film at the edge falls short
//! of the interior by at most `end_deficit`.

use serde::{Deserialize, Serialize};

use crate::footprint::Footprint;
use crate::CoatError;

/// Options of [`tune_raster`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RasterTuneOptions {
    /// Width of the plate the layout is judged on, metres (default 0.30, about a patch of the
    /// demonstrator).
    pub plate_width: f64,
    /// Largest edge offset tried (strokes beyond the edge), metres; `None` (default): the
    /// footprint's effect radius (2σ for the Gaussian, R, or the across semi-axis a).
    pub max_edge_offset: Option<f64>,
    /// Points across the plate where the film is evaluated (default 600).
    pub samples: usize,
    /// Largest film deficit accepted at a stroke end (default 0.02 = 2 %).
    pub end_deficit: f64,
}

impl Default for RasterTuneOptions {
    fn default() -> Self {
        Self {
            plate_width: 0.30,
            max_edge_offset: None,
            samples: 600,
            end_deficit: 0.02,
        }
    }
}

/// One raster layout on the plate and its CV.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RasterLayout {
    /// Number of strokes.
    pub strokes: usize,
    /// Stroke spacing, metres.
    pub spacing: f64,
    /// Distance of the outer strokes beyond the plate's edges, metres (negative: inside).
    pub edge_offset: f64,
    /// CV of the film across the plate (fraction).
    pub cv: f64,
    /// Lowest film across the plate relative to its mean.
    pub min_relative: f64,
}

/// The result of [`tune_raster`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RasterTuning {
    /// The plate width judged on, metres.
    pub plate_width: f64,
    /// The plain rule: spacing at most `2r − overlap`, outer strokes on the edges.
    pub plain: RasterLayout,
    /// The original's rule: plain spacing, strokes trimmed r/2 inside the border.
    pub original: RasterLayout,
    /// The optimised layout (at most the plain rule's stroke count).
    pub optimised: RasterLayout,
    /// How far strokes should run past an outer edge along their direction, metres.
    pub end_extension: f64,
}

/// The effect radius the plain rule refers to.
fn effect_radius(fp: &Footprint) -> f64 {
    match *fp {
        Footprint::Gaussian { sigma, .. } => 2.0 * sigma,
        Footprint::Beta { radius, .. } => radius,
        Footprint::DoubleBeta { a, .. } => a,
    }
}

/// The film CV (and min/mean) across a plate of `width` under `strokes` strokes whose outer ones
/// lie `edge_offset` beyond the edges, from `samples` midpoints.
#[must_use]
pub fn raster_cv(
    fp: &Footprint,
    width: f64,
    strokes: usize,
    edge_offset: f64,
    samples: usize,
) -> (f64, f64) {
    raster_cv_by(
        &|x| fp.cross_profile(x),
        fp.support_radius(),
        width,
        strokes,
        edge_offset,
        samples,
    )
}

/// The cross profile tabulated over `[0, r]` (it is even), linearly interpolated: the search of
/// [`tune_raster`] evaluates it millions of times.
struct ProfileTable {
    h: f64,
    values: Vec<f64>,
}

impl ProfileTable {
    const INTERVALS: usize = 8192;

    fn new(fp: &Footprint) -> Self {
        let r = fp.support_radius();
        let h = r / Self::INTERVALS as f64;
        let values = (0..=Self::INTERVALS)
            .map(|i| fp.cross_profile(i as f64 * h))
            .collect();
        Self { h, values }
    }

    fn at(&self, x: f64) -> f64 {
        let t = x.abs() / self.h;
        let i = t.floor() as usize;
        if i >= Self::INTERVALS {
            return if i == Self::INTERVALS {
                self.values[i]
            } else {
                0.0
            };
        }
        let f = t - i as f64;
        self.values[i] * (1.0 - f) + self.values[i + 1] * f
    }
}

fn raster_cv_by(
    profile: &dyn Fn(f64) -> f64,
    r: f64,
    width: f64,
    strokes: usize,
    edge_offset: f64,
    samples: usize,
) -> (f64, f64) {
    let n = strokes.max(1);
    let m = samples.max(2);
    let span = width + 2.0 * edge_offset;
    let s = if n > 1 { span / (n - 1) as f64 } else { 0.0 };
    let mut vals = Vec::with_capacity(m);
    for i in 0..m {
        let x = (i as f64 + 0.5) / m as f64 * width;
        let mut v = 0.0;
        for k in 0..n {
            let c = -edge_offset + k as f64 * s;
            if (x - c).abs() < r {
                v += profile(x - c);
            }
        }
        vals.push(v);
    }
    let mean = vals.iter().sum::<f64>() / m as f64;
    if mean <= 0.0 {
        return (f64::INFINITY, 0.0);
    }
    let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / m as f64;
    let min = vals.iter().copied().fold(f64::INFINITY, f64::min);
    (var.sqrt() / mean, min / mean)
}

fn layout(fp: &Footprint, w: f64, n: usize, e: f64, samples: usize) -> RasterLayout {
    let (cv, min_relative) = raster_cv(fp, w, n, e, samples);
    RasterLayout {
        strokes: n,
        spacing: if n > 1 {
            (w + 2.0 * e) / (n - 1) as f64
        } else {
            0.0
        },
        edge_offset: e,
        cv,
        min_relative,
    }
}

/// Choose the spacing and edge offset that minimise the film CV for `fp` on a plate
/// (`opts.plate_width`), with no more strokes than the plain rule with spacing `plain_spacing`
/// (= 2r − overlap) needs, and report it beside the plain and the original layouts.
///
/// # Errors
/// [`CoatError::Invalid`] for an invalid footprint, spacing or options.
pub fn tune_raster(
    fp: &Footprint,
    plain_spacing: f64,
    opts: &RasterTuneOptions,
) -> Result<RasterTuning, CoatError> {
    fp.validate()?;
    let w = opts.plate_width;
    if !(plain_spacing.is_finite() && plain_spacing > 0.0) {
        return Err(CoatError::Invalid(format!(
            "raster spacing must be finite and > 0, got {plain_spacing}"
        )));
    }
    if !(w.is_finite() && w > 0.0) || opts.samples < 2 {
        return Err(CoatError::Invalid(format!(
            "raster tuning plate_width must be > 0 and samples ≥ 2, got {w} and {}",
            opts.samples
        )));
    }
    if !(opts.end_deficit > 0.0 && opts.end_deficit < 0.5) {
        return Err(CoatError::Invalid(format!(
            "raster tuning end_deficit must be in (0, 0.5), got {}",
            opts.end_deficit
        )));
    }
    let r = effect_radius(fp);
    let e_max = opts.max_edge_offset.unwrap_or(r).max(0.0);
    let m = opts.samples;
    let n_plain = (w / plain_spacing).ceil() as usize + 1;
    let plain = layout(fp, w, n_plain, 0.0, m);
    let n_orig = (((w - r) / plain_spacing).ceil().max(0.0) as usize + 1).max(1);
    let original = layout(fp, w, n_orig, -r / 2.0, m);

    let mut best = plain;
    // The search on the tabulated profile; the layouts reported use the closed form.
    let table = ProfileTable::new(fp);
    let rs = fp.support_radius();
    let cv_at = |n: usize, e: f64| raster_cv_by(&|x| table.at(x), rs, w, n, e, m).0;
    for n in 2..=n_plain {
        // Coarse scan of the edge offset from −s/2 (inside) to e_max, then golden section
        // around the best grid point.
        let lo = -(w / (n - 1) as f64) / 2.0;
        let steps = 80;
        let at = |i: usize| lo + (e_max - lo) * i as f64 / steps as f64;
        let (mut bi, mut bcv) = (0, f64::INFINITY);
        for i in 0..=steps {
            let cv = cv_at(n, at(i));
            if cv < bcv {
                (bi, bcv) = (i, cv);
            }
        }
        let (mut a, mut b) = (at(bi.saturating_sub(1)), at((bi + 1).min(steps)));
        let g = (5.0_f64.sqrt() - 1.0) / 2.0;
        for _ in 0..40 {
            let c = b - g * (b - a);
            let d = a + g * (b - a);
            if cv_at(n, c) < cv_at(n, d) {
                b = d;
            } else {
                a = c;
            }
        }
        let cand = layout(fp, w, n, 0.5 * (a + b), m);
        let coarse = layout(fp, w, n, at(bi), m);
        let cand = if cand.cv <= coarse.cv { cand } else { coarse };
        if cand.cv < best.cv - 1e-12 {
            best = cand;
        }
    }

    // Stroke ends: the along profile's cumulative share up to the edge must reach 1 − deficit.
    let k = 2000;
    let h = 2.0 * rs / f64::from(k);
    let prof: Vec<f64> = (0..k)
        .map(|i| fp.along_profile(-rs + (f64::from(i) + 0.5) * h))
        .collect();
    let total: f64 = prof.iter().sum();
    let mut acc = 0.0;
    let mut end_extension = rs;
    for (i, p) in prof.iter().enumerate() {
        acc += p;
        if acc >= (1.0 - opts.end_deficit) * total {
            end_extension = -rs + (f64::from(i as u32) + 1.0) * h;
            break;
        }
    }
    Ok(RasterTuning {
        plate_width: w,
        plain,
        original,
        optimised: best,
        end_extension,
    })
}

/// The stroke layout a task's paths use: the stroke spacing and how far strokes run past
/// outer edges.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StrokeLayout {
    /// Stroke spacing on the surface, metres.
    pub spacing: f64,
    /// Stroke extension past outer edges, metres.
    pub end_extension: f64,
}

/// The stroke layout of a task (closing the loop of the coating model into the paths): for a
/// spray task the spacing of the optimised layout of [`tune_raster`] (default options, the
/// task's gun, at most the plain rule's stroke count on the 0.30 m plate) and its end extension;
/// for a dry task, or when tuning fails, the plain rule `2r − overlap` and the tool radius.
#[must_use]
pub fn stroke_layout(t: &rosi_cell::TaskSettings) -> StrokeLayout {
    let plain = StrokeLayout {
        spacing: t.stroke_spacing(),
        end_extension: t.tool_radius,
    };
    if t.process != rosi_cell::Process::Spray {
        return plain;
    }
    let gun = crate::SprayGun::for_task(t);
    match tune_raster(
        &gun.footprint,
        t.stroke_spacing(),
        &RasterTuneOptions::default(),
    ) {
        Ok(r) if r.optimised.spacing.is_finite() && r.optimised.spacing > 0.0 => StrokeLayout {
            spacing: r.optimised.spacing,
            end_extension: r.end_extension,
        },
        _ => plain,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_table_matches_the_closed_form() {
        for fp in [
            Footprint::gaussian_for_radius(0.05),
            Footprint::Beta {
                radius: 0.05,
                beta: 2.5,
            },
        ] {
            let t = ProfileTable::new(&fp);
            let peak = fp.cross_profile(0.0);
            let r = fp.support_radius();
            for i in 0..=1000 {
                let x = -1.1 * r + 2.2 * r * f64::from(i) / 1000.0;
                let (a, b) = (t.at(x), fp.cross_profile(x));
                assert!((a - b).abs() < 1e-5 * peak, "{fp:?} x={x}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn optimised_beats_plain_and_original_for_the_project_gun() {
        let fp = Footprint::gaussian_for_radius(0.05);
        let t = tune_raster(&fp, 0.05, &RasterTuneOptions::default()).unwrap();
        assert!(t.optimised.cv < t.plain.cv, "{t:?}");
        assert!(t.plain.cv < t.original.cv, "{t:?}");
        assert!(t.optimised.strokes <= t.plain.strokes);
        // Gaussian: Φ(e/σ) = 0.98 → e ≈ 2.054σ.
        assert!(
            (t.end_extension - 2.054 * 0.025).abs() < 1e-3,
            "{}",
            t.end_extension
        );
    }

    #[test]
    fn interior_ripple_of_the_plain_rule_is_tiny_for_r_equal_two_sigma() {
        // Wide plate with strokes far beyond the edges: only the ripple remains. For Gaussians
        // at spacing s the relative ripple amplitude is about 2·exp(−2π²σ²/s²) (Poisson sum),
        // CV = amplitude/√2.
        let fp = Footprint::gaussian_for_radius(0.05);
        let s = 0.05;
        // Plate 0.7 m = 14 periods; 21 strokes from −0.15 to 0.85 m: spacing exactly 0.05.
        let (cv, _) = raster_cv(&fp, 0.7, 21, 0.15, 4000);
        let amp = 2.0 * (-2.0 * std::f64::consts::PI.powi(2) * 0.025_f64.powi(2) / (s * s)).exp();
        assert!(
            (cv - amp / 2.0_f64.sqrt()).abs() < 0.05 * amp,
            "{cv} vs {amp}"
        );
    }

    #[test]
    fn bad_input_is_named() {
        let fp = Footprint::gaussian_for_radius(0.05);
        let e = tune_raster(&fp, 0.0, &RasterTuneOptions::default()).unwrap_err();
        assert!(e.to_string().contains("spacing"));
    }
}
