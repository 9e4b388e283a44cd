//! Sources: a footprint at a reference distance with a strength, and the projection of the
//! reference-plane rate onto a free-form surface (Wu & Tang eq. 3, coating.md §4.2).

use rosi_cell::{Process, TaskSettings};
use rosi_core::math::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::footprint::{Footprint, FootprintEval};
use crate::CoatError;

/// A deposition source (spray gun or hot-air gun) in general form: the rate on a surface point
/// is `strength · density(x, y) · h² · cos α / (|g p|² · cos³ θ)` (inverse-square distance and
/// cosine incidence relative to the reference plane at stand-off `h`), where `(x, y)` is where
/// the ray from the gun through the point crosses the reference plane, θ the angle between that
/// ray and the spray axis and α the angle between the point's normal and the direction back to
/// the gun. Zero when α ≥ 90° (faces turned away), behind the gun, or beyond `max_range · h`
/// along the axis. On the reference plane itself the factor is 1: the rate there is exactly
/// `strength · density`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceModel {
    /// The pattern on the reference plane.
    pub footprint: Footprint,
    /// The reference distance h (the task's stand-off), metres.
    pub standoff: f64,
    /// What leaves the source per second and would land on an infinite reference plane: dry-film
    /// volume (m³/s) for a spray gun, so the field is a thickness in metres; absorbed heat (W)
    /// for a dryer, so the field is a dose in J/m².
    pub strength: f64,
    /// No deposition beyond this multiple of the stand-off along the axis (the jet has spent its
    /// momentum). Default 2.5.
    pub max_range: f64,
}

/// Default [`SourceModel::max_range`].
pub const DEFAULT_MAX_RANGE: f64 = 2.5;

impl SourceModel {
    /// Check the parameters.
    ///
    /// # Errors
    /// [`CoatError::Invalid`] naming the bad field.
    pub fn validate(&self) -> Result<(), CoatError> {
        self.footprint.validate()?;
        for (name, v) in [
            ("standoff", self.standoff),
            ("strength", self.strength),
            ("max_range", self.max_range),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(CoatError::Invalid(format!(
                    "source {name} must be finite and > 0, got {v}"
                )));
            }
        }
        if self.max_range <= 1.0 {
            return Err(CoatError::Invalid(format!(
                "source max_range must be > 1 (a multiple of the stand-off), got {}",
                self.max_range
            )));
        }
        Ok(())
    }

    /// The same source with another strength.
    #[must_use]
    pub fn with_strength(mut self, strength: f64) -> Self {
        self.strength = strength;
        self
    }
}

/// The state of the source at one instant: position, axis, and the across/along directions of
/// the footprint (perpendicular to the axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GunState {
    /// Source (TCP) position.
    pub pos: Point3,
    /// Unit spray axis, from the gun towards the surface.
    pub dir: Vector3,
    /// Unit vector across the travel direction (footprint `x`).
    pub across: Vector3,
    /// Unit vector along the travel direction (footprint `y`).
    pub along: Vector3,
}

/// A [`SourceModel`] prepared for the inner loop.
#[derive(Clone, Copy, Debug)]
pub struct SourceEval {
    ev: FootprintEval,
    h: f64,
    h2: f64,
    strength: f64,
    z_max: f64,
    /// tan² of the cone half-angle that holds the support.
    tan2: f64,
}

impl SourceEval {
    /// Prepare `m` (assumed valid).
    #[must_use]
    pub fn new(m: &SourceModel) -> Self {
        let ev = m.footprint.evaluator();
        Self {
            ev,
            h: m.standoff,
            h2: m.standoff * m.standoff,
            strength: m.strength,
            z_max: m.max_range * m.standoff,
            tan2: ev.support_radius_sq() / (m.standoff * m.standoff),
        }
    }

    /// The deposition rate (strength units per m² per second) at surface point `p` with unit
    /// normal `n` from the source in state `g`; 0 outside the cone, for faces turned away and
    /// beyond the range. Occlusion is not checked here.
    #[inline]
    #[must_use]
    pub fn rate(&self, g: &GunState, p: &Point3, n: &Vector3) -> f64 {
        let w = p - g.pos;
        let z = w.dot(&g.dir);
        if z <= 0.0 || z > self.z_max {
            return 0.0;
        }
        let ww = w.norm_squared();
        let lateral2 = ww - z * z;
        if lateral2 > self.tan2 * z * z {
            return 0.0;
        }
        let facing = -n.dot(&w);
        if facing <= 0.0 {
            return 0.0;
        }
        // Where the ray crosses the reference plane.
        let s = self.h / z;
        let x = w.dot(&g.across) * s;
        let y = w.dot(&g.along) * s;
        let d = self.ev.density(x, y);
        if d == 0.0 {
            return 0.0;
        }
        // h² cos α / (|w|² cos³ θ) with cos α = facing/|w|, cos θ = z/|w|: h²·facing/z³.
        self.strength * d * self.h2 * facing / (z * z * z)
    }

    /// The reference distance h.
    #[must_use]
    pub fn standoff(&self) -> f64 {
        self.h
    }
}

/// A spray gun: footprint, stand-off, and the paint flow that sets the deposition strength.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SprayGun {
    /// The pattern on the reference plane (default: Gaussian with r = 2σ from the task's tool
    /// effect radius).
    pub footprint: Footprint,
    /// Stand-off, metres (default: the task's).
    pub standoff: f64,
    /// Liquid paint flow, m³/s (default 2.0e-6 m³/s = 120 cm³/min).
    pub flow_rate: f64,
    /// Volume fraction of solids in the paint, the part that stays as dry film (default 0.40).
    pub solids_fraction: f64,
    /// Fraction of the sprayed solids that would land on an infinite plate at stand-off (the rest
    /// is bounce-back and overspray mist; default 0.65, the usual legislative minimum).
    pub deposition_efficiency: f64,
    /// See [`SourceModel::max_range`] (default 2.5).
    pub max_range: f64,
}

impl SprayGun {
    /// The gun for a task's process parameters (footprint from its tool radius, its stand-off)
    /// with the default flow: at the default task (r = 50 mm, 150 mm stand-off, 200 mm/s, 50 mm
    /// spacing) this builds about 52 µm of dry film.
    #[must_use]
    pub fn for_task(t: &TaskSettings) -> Self {
        Self {
            footprint: Footprint::gaussian_for_radius(t.tool_radius),
            standoff: t.standoff,
            ..Self::default()
        }
    }

    /// Dry-film volume landing on an infinite plate per second, m³/s.
    #[must_use]
    pub fn film_volume_rate(&self) -> f64 {
        self.flow_rate * self.solids_fraction * self.deposition_efficiency
    }

    /// Solids leaving the gun per second, m³/s (the denominator of the transfer efficiency).
    #[must_use]
    pub fn solids_rate(&self) -> f64 {
        self.flow_rate * self.solids_fraction
    }

    /// The source: thickness in metres.
    #[must_use]
    pub fn source(&self) -> SourceModel {
        SourceModel {
            footprint: self.footprint,
            standoff: self.standoff,
            strength: self.film_volume_rate(),
            max_range: self.max_range,
        }
    }

    /// The nominal film on a plane from an endless raster at `speed` (m/s) and `spacing` (m):
    /// `film_volume_rate / (speed · spacing)`, metres.
    #[must_use]
    pub fn nominal_film(&self, speed: f64, spacing: f64) -> f64 {
        self.film_volume_rate() / (speed * spacing)
    }
}

impl Default for SprayGun {
    /// The gun of the default spray task.
    fn default() -> Self {
        Self {
            footprint: Footprint::gaussian_for_radius(0.050),
            standoff: 0.150,
            flow_rate: 2.0e-6,
            solids_fraction: 0.40,
            deposition_efficiency: 0.65,
            max_range: DEFAULT_MAX_RANGE,
        }
    }
}

/// A hot-air (or IR) dryer: footprint, stand-off and the heat it puts into the surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dryer {
    /// The heat pattern on the reference plane (default: Gaussian with r = 2σ from the task's
    /// tool effect radius).
    pub footprint: Footprint,
    /// Stand-off, metres.
    pub standoff: f64,
    /// Electrical power, W (default 1500 W, a hand-held hot-air gun).
    pub power: f64,
    /// Share of the power absorbed by a plate at stand-off (default 0.3).
    pub absorbed_fraction: f64,
    /// See [`SourceModel::max_range`] (default 2.5).
    pub max_range: f64,
}

impl Dryer {
    /// The dryer for a task's process parameters.
    #[must_use]
    pub fn for_task(t: &TaskSettings) -> Self {
        Self {
            footprint: Footprint::gaussian_for_radius(t.tool_radius),
            standoff: t.standoff,
            ..Self::default()
        }
    }

    /// The source: dose in J/m².
    #[must_use]
    pub fn source(&self) -> SourceModel {
        SourceModel {
            footprint: self.footprint,
            standoff: self.standoff,
            strength: self.power * self.absorbed_fraction,
            max_range: self.max_range,
        }
    }
}

impl Default for Dryer {
    /// The dryer of the default drying task (r = 75 mm, 100 mm stand-off).
    fn default() -> Self {
        Self {
            footprint: Footprint::gaussian_for_radius(0.075),
            standoff: 0.100,
            power: 1500.0,
            absorbed_fraction: 0.3,
            max_range: DEFAULT_MAX_RANGE,
        }
    }
}

/// The source model of a task: a [`SprayGun`] for spraying, a [`Dryer`] for drying.
#[must_use]
pub fn source_for_task(t: &TaskSettings) -> SourceModel {
    match t.process {
        Process::Spray => SprayGun::for_task(t).source(),
        Process::Dry => Dryer::for_task(t).source(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_task_builds_about_fifty_microns() {
        let p = rosi_cell::Project::default();
        let gun = SprayGun::for_task(&p.tasks[0]);
        let film = gun.nominal_film(p.tasks[0].speed, p.tasks[0].stroke_spacing());
        assert!((film - 52e-6).abs() < 1e-7, "{film}");
        assert_eq!(gun.standoff, 0.150);
        gun.source().validate().unwrap();
    }

    #[test]
    fn rate_on_the_reference_plane_is_the_footprint() {
        let m = SprayGun::default().source();
        let e = SourceEval::new(&m);
        let g = GunState {
            pos: Point3::new(0.0, 0.0, 0.15),
            dir: -Vector3::z(),
            across: Vector3::y(),
            along: Vector3::x(),
        };
        let n = Vector3::z();
        for (x, y) in [(0.0, 0.0), (0.02, 0.01), (-0.04, 0.03)] {
            let r = e.rate(&g, &Point3::new(y, x, 0.0), &n);
            let want = m.strength * m.footprint.density(x, y);
            assert!((r - want).abs() < 1e-12 * want.max(1e-30), "{r} vs {want}");
        }
        // Behind the gun, beyond range, turned away: nothing.
        assert_eq!(e.rate(&g, &Point3::new(0.0, 0.0, 0.2), &n), 0.0);
        assert_eq!(e.rate(&g, &Point3::new(0.0, 0.0, -0.5), &n), 0.0);
        assert_eq!(e.rate(&g, &Point3::new(0.0, 0.0, 0.0), &-n), 0.0);
    }

    #[test]
    fn bad_source_is_named() {
        let m = SprayGun {
            flow_rate: -1.0,
            ..SprayGun::default()
        }
        .source();
        assert!(m.validate().unwrap_err().to_string().contains("strength"));
    }
}
