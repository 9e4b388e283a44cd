//! Film (or heat dose) accumulated over timed trajectories at area-weighted surface samples.
//!
//! Time integration (Wu & Tang eq. 4): each trajectory interval with the tool on is cut into
//! sub-steps so that the TCP travels at most `step_fraction · scale` per sub-step (σ/4 for the
//! Gaussian by default) and the spray axis sweeps at most that distance at stand-off
//! (`h · Δangle`); each sub-step deposits `rate(midpoint) · Δt` (midpoint rule). With σ/4 steps a
//! straight stroke reproduces the continuous integral to far better than 0.1 %.

use rayon::prelude::*;
use rosi_core::ids::FaceId;
use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::TriMesh;
use rosi_core::path::Trajectory;
use serde::{Deserialize, Serialize};

use crate::bvh::TriangleBvh;
use crate::model::{GunState, SourceEval, SourceModel};
use crate::CoatError;

/// Options of the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationOptions {
    /// Largest TCP travel (and axis sweep at stand-off) per time sub-step, as a fraction of the
    /// footprint scale ([`crate::Footprint::scale`], σ for the Gaussian). Default 0.25.
    pub step_fraction: f64,
    /// Largest sample spacing on the surface, as a fraction of the footprint scale: faces with a
    /// longer edge are split into k² equal sub-triangles whose centroids are the samples.
    /// Default 0.5 (σ/2: a Gaussian is then sampled at ≥ 4 points per ±σ, and ripple of the
    /// usual spacings, period ≥ 2σ, at ≥ 4 points per period).
    pub sample_fraction: f64,
    /// Ray-cast contributions against the part (the part shadows its own far side; default
    /// true).
    pub occlusion: bool,
    /// Visibility of a sample is re-tested only after the gun has moved this fraction of the
    /// footprint scale since the sample's last test (visibility depends on the gun position
    /// only); shadow edges are resolved to that much gun travel. Default 1.0 (σ); 0 tests every
    /// sub-step.
    pub visibility_fraction: f64,
    /// Start offset of occlusion rays along the sample's normal, and hit tolerance, metres
    /// (default 1e-6).
    pub occlusion_eps: f64,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        Self {
            step_fraction: 0.25,
            sample_fraction: 0.5,
            occlusion: true,
            visibility_fraction: 1.0,
            occlusion_eps: 1e-6,
        }
    }
}

impl SimulationOptions {
    /// Check the fields.
    ///
    /// # Errors
    /// [`CoatError::Invalid`] naming the bad field.
    pub fn validate(&self) -> Result<(), CoatError> {
        for (name, v) in [
            ("step_fraction", self.step_fraction),
            ("sample_fraction", self.sample_fraction),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 2.0) {
                return Err(CoatError::Invalid(format!(
                    "simulation {name} must be in (0, 2], got {v}"
                )));
            }
        }
        if !(self.visibility_fraction.is_finite() && self.visibility_fraction >= 0.0) {
            return Err(CoatError::Invalid(format!(
                "simulation visibility_fraction must be finite and ≥ 0, got {}",
                self.visibility_fraction
            )));
        }
        if !(self.occlusion_eps.is_finite() && self.occlusion_eps >= 0.0) {
            return Err(CoatError::Invalid(format!(
                "simulation occlusion_eps must be finite and ≥ 0, got {}",
                self.occlusion_eps
            )));
        }
        Ok(())
    }
}

/// Area-weighted sample points of a mesh: per face, the centroids of a k×k split into equal
/// sub-triangles (k from the longest edge and the spacing), each carrying `area / k²`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceSamples {
    /// Sample positions.
    pub points: Vec<Point3>,
    /// Unit normals (the face's).
    pub normals: Vec<Vector3>,
    /// Areas, m².
    pub areas: Vec<f64>,
    /// The face of each sample.
    pub faces: Vec<FaceId>,
    /// For face `f`, its samples are `face_start[f]..face_start[f + 1]`.
    pub face_start: Vec<usize>,
}

impl SurfaceSamples {
    /// Samples of `mesh` no further apart than about `spacing` (degenerate faces get none).
    #[must_use]
    pub fn new(mesh: &TriMesh, spacing: f64) -> Self {
        let mut s = Self::default();
        s.face_start.push(0);
        for f in mesh.face_ids() {
            let t = mesh.triangle(f);
            if let Some(n) = mesh.face_normal(f) {
                let longest = (t[1] - t[0])
                    .norm()
                    .max((t[2] - t[1]).norm())
                    .max((t[0] - t[2]).norm());
                let k = if spacing > 0.0 {
                    ((longest / spacing).ceil() as usize).clamp(1, 64)
                } else {
                    1
                };
                let a = mesh.face_area(f) / (k * k) as f64;
                let kf = k as f64;
                let mut push = |u: f64, v: f64| {
                    let p = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                    s.points.push(p);
                    s.normals.push(n);
                    s.areas.push(a);
                    s.faces.push(f);
                };
                for i in 0..k {
                    for j in 0..k - i {
                        let (i, j) = (i as f64, j as f64);
                        push((i + 1.0 / 3.0) / kf, (j + 1.0 / 3.0) / kf);
                        if i + j + 2.0 <= kf {
                            push((i + 2.0 / 3.0) / kf, (j + 2.0 / 3.0) / kf);
                        }
                    }
                }
            }
            s.face_start.push(s.points.len());
        }
        s
    }

    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// The part prepared for simulation: its occlusion BVH and its surface samples.
#[derive(Clone, Debug)]
pub struct Scene<'a> {
    /// The world-frame part.
    pub mesh: &'a TriMesh,
    /// Occlusion hierarchy over its triangles.
    pub bvh: TriangleBvh,
    /// The evaluation points.
    pub samples: SurfaceSamples,
}

impl<'a> Scene<'a> {
    /// Prepare `mesh` with samples spaced `opts.sample_fraction · scale` (use the smallest
    /// [`crate::Footprint::scale`] of the sources you will simulate).
    #[must_use]
    pub fn new(mesh: &'a TriMesh, scale: f64, opts: &SimulationOptions) -> Self {
        Self {
            mesh,
            bvh: TriangleBvh::build(mesh),
            samples: SurfaceSamples::new(mesh, opts.sample_fraction * scale),
        }
    }
}

/// What a source left on the part.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// The accumulated value per sample (film thickness in metres for a spray gun, dose in
    /// J/m² for a dryer).
    pub values: Vec<f64>,
    /// Seconds with the tool on.
    pub on_time: f64,
    /// `strength · on_time`: what would have landed on an infinite plate.
    pub emitted: f64,
    /// `Σ value · area` over the samples: what landed on the part.
    pub landed: f64,
    /// Number of time sub-steps simulated.
    pub substeps: usize,
}

impl Field {
    /// The area-weighted mean value per face (NaN for faces without samples).
    #[must_use]
    pub fn face_values(&self, samples: &SurfaceSamples) -> Vec<f64> {
        samples
            .face_start
            .windows(2)
            .map(|w| {
                let (a, v) = (w[0]..w[1]).fold((0.0, 0.0), |(a, v), i| {
                    (a + samples.areas[i], v + samples.areas[i] * self.values[i])
                });
                if a > 0.0 {
                    v / a
                } else {
                    f64::NAN
                }
            })
            .collect()
    }
}

/// One time sub-step of the source: its state and duration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GunEvent {
    /// Position, axis and footprint orientation at the sub-step's midpoint.
    pub state: GunState,
    /// Duration, seconds.
    pub dt: f64,
}

/// A unit vector perpendicular to `d` (deterministic).
fn any_perpendicular(d: &Vector3) -> Vector3 {
    let a = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let p = a - d * a.dot(d);
    p / p.norm()
}

/// Consecutive events bounded together for culling: positions within `radius` of `centre`,
/// axes within `spread` (rad) of `axis`.
#[derive(Clone, Debug)]
struct EventChunk {
    range: std::ops::Range<usize>,
    centre: Point3,
    radius: f64,
    axis: Vector3,
    spread: f64,
}

/// Events per culling chunk.
const CHUNK: usize = 16;

impl EventChunk {
    /// Whether a point may lie inside the cone (half-angle `half_angle`, range `z_max`) of any
    /// event of the chunk (conservative).
    #[cfg(test)]
    fn may_reach(&self, p: &Point3, half_angle: f64, z_max: f64) -> bool {
        self.cone(half_angle).may_reach(self, p, z_max)
    }

    /// The chunk's cone bound for sources of half-angle `half_angle`.
    fn cone(&self, half_angle: f64) -> ChunkCone {
        let a = (half_angle + self.spread).min(std::f64::consts::PI);
        ChunkCone {
            cos_a: a.cos(),
            sin_a: a.sin(),
            wide: a >= std::f64::consts::FRAC_PI_2,
        }
    }
}

/// The angle bound `a = half_angle + spread` of a chunk as its cosine and sine, so that the
/// culling test needs no trigonometric calls: a point at distance `d` from the chunk's centre
/// and angle `θ` from its axis may be reached when `θ ≤ a + asin(radius/d)`.
#[derive(Clone, Copy, Debug)]
struct ChunkCone {
    cos_a: f64,
    sin_a: f64,
    wide: bool,
}

impl ChunkCone {
    #[inline]
    fn may_reach(&self, c: &EventChunk, p: &Point3, z_max: f64) -> bool {
        let w = p - c.centre;
        let d2 = w.norm_squared();
        let r2 = c.radius * c.radius;
        if d2 <= r2 {
            return true;
        }
        let z = w.dot(&c.axis);
        if z > z_max + c.radius {
            return false;
        }
        let d = d2.sqrt();
        // β = asin(ρ), ρ = radius/d < 1; a + β ≥ π (every direction) only when a ≥ π/2 and
        // ρ ≥ sin a.
        let rho = c.radius / d;
        if self.wide && rho >= self.sin_a {
            return true;
        }
        // θ ≤ a + β ⟺ cos θ ≥ cos(a + β) (both in [0, π]).
        let cos_ab = self.cos_a * (1.0 - rho * rho).sqrt() - self.sin_a * rho;
        z >= cos_ab * d
    }
}

fn event_chunks(events: &[GunEvent]) -> Vec<EventChunk> {
    let mut out = Vec::with_capacity(events.len().div_ceil(CHUNK));
    let mut s = 0;
    while s < events.len() {
        let e = (s + CHUNK).min(events.len());
        let k = (e - s) as f64;
        let centre = Point3::from(
            events[s..e]
                .iter()
                .fold(Vector3::zeros(), |a, ev| a + ev.state.pos.coords)
                / k,
        );
        let radius = events[s..e]
            .iter()
            .map(|ev| (ev.state.pos - centre).norm())
            .fold(0.0, f64::max);
        let sum = events[s..e]
            .iter()
            .fold(Vector3::zeros(), |a, ev| a + ev.state.dir);
        let (axis, spread) = match sum.try_normalize(1e-9) {
            Some(a) => (
                a,
                events[s..e]
                    .iter()
                    .map(|ev| ev.state.dir.dot(&a).clamp(-1.0, 1.0).acos())
                    .fold(0.0, f64::max),
            ),
            None => (Vector3::z(), std::f64::consts::PI),
        };
        out.push(EventChunk {
            range: s..e,
            centre,
            radius,
            axis,
            spread: spread + 1e-9,
        });
        s = e;
    }
    out
}

/// Short tool-on intervals being merged into one event (see [`gun_events`]).
struct Group {
    start: Point3,
    start_dir: Vector3,
    end: Point3,
    dt: f64,
    pos_moment: Vector3,
    dir_moment: Vector3,
}

impl Group {
    fn new(start: Point3, start_dir: Vector3) -> Self {
        Self {
            start,
            start_dir,
            end: start,
            dt: 0.0,
            pos_moment: Vector3::zeros(),
            dir_moment: Vector3::zeros(),
        }
    }

    fn add(
        &mut self,
        a: &rosi_core::path::TrajectorySample,
        b: &rosi_core::path::TrajectorySample,
        dt: f64,
        da: &Vector3,
        db: &Vector3,
    ) {
        let mid = (a.tcp.coords + b.tcp.coords) * 0.5;
        let d = (da + db).try_normalize(1e-12).unwrap_or(*da);
        self.pos_moment += mid * dt;
        self.dir_moment += d * dt;
        self.dt += dt;
        self.end = b.tcp;
    }

    fn flush(self, out: &mut Vec<GunEvent>, along_prev: &mut Option<Vector3>) {
        if self.dt <= 0.0 {
            return;
        }
        let pos = Point3::from(self.pos_moment / self.dt);
        let d = self
            .dir_moment
            .try_normalize(1e-12)
            .unwrap_or(self.start_dir);
        push_event(out, along_prev, pos, d, &(self.end - self.start), self.dt);
    }
}

/// One event at `pos` with axis `d` travelling along `travel` (its footprint frame: `along`
/// the travel projected off the axis, or the previous event's when there is none).
fn push_event(
    out: &mut Vec<GunEvent>,
    along_prev: &mut Option<Vector3>,
    pos: Point3,
    d: Vector3,
    travel: &Vector3,
    dt: f64,
) {
    let proj = travel - d * travel.dot(&d);
    let along = if proj.norm() > 1e-12 {
        proj / proj.norm()
    } else {
        match *along_prev {
            Some(p) => {
                let q = p - d * p.dot(&d);
                q.try_normalize(1e-9)
                    .unwrap_or_else(|| any_perpendicular(&d))
            }
            None => any_perpendicular(&d),
        }
    };
    *along_prev = Some(along);
    out.push(GunEvent {
        state: GunState {
            pos,
            dir: d,
            across: d.cross(&along),
            along,
        },
        dt,
    });
}

/// Cut the tool-on intervals of `traj` into sub-steps of at most `step` metres of TCP travel
/// (and of axis sweep at distance `standoff`).
///
/// # Errors
/// [`CoatError::Invalid`] for non-finite samples, a zero spray direction or time running
/// backwards (naming the sample).
pub fn gun_events(traj: &Trajectory, step: f64, standoff: f64) -> Result<Vec<GunEvent>, CoatError> {
    let s = &traj.samples;
    for (i, x) in s.iter().enumerate() {
        let ok = x.t.is_finite()
            && x.tcp.iter().all(|v| v.is_finite())
            && x.dir.iter().all(|v| v.is_finite())
            && x.dir.norm() > 1e-9;
        if !ok {
            return Err(CoatError::Invalid(format!(
                "trajectory {}: sample {i} is not finite or has no spray direction",
                traj.task
            )));
        }
        if i > 0 && x.t < s[i - 1].t {
            return Err(CoatError::Invalid(format!(
                "trajectory {}: time runs backwards at sample {i} ({} s < {} s)",
                traj.task,
                x.t,
                s[i - 1].t
            )));
        }
    }
    let mut out = Vec::new();
    let mut along_prev: Option<Vector3> = None;
    // Consecutive short tool-on intervals (a densely sampled trajectory) are merged into one
    // event while their span stays within a step: its position and axis are the time-weighted
    // means of the intervals' midpoints (the first moment of the dwell is kept).
    let mut group: Option<Group> = None;
    for w in s.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let dt = b.t - a.t;
        if !a.tool_on || dt <= 0.0 {
            if let Some(g) = group.take() {
                g.flush(&mut out, &mut along_prev);
            }
            continue;
        }
        let (da, db) = (a.dir / a.dir.norm(), b.dir / b.dir.norm());
        let travel = b.tcp - a.tcp;
        let sweep = standoff * da.angle(&db);
        let n = ((travel.norm().max(sweep) / step).ceil() as usize).max(1);
        if n == 1 {
            if let Some(g) = &mut group {
                let span = (b.tcp - g.start).norm();
                let span_sweep = standoff * g.start_dir.angle(&db);
                if span <= step && span_sweep <= step {
                    g.add(a, b, dt, &da, &db);
                    continue;
                }
            }
            if let Some(g) = group.take() {
                g.flush(&mut out, &mut along_prev);
            }
            let mut g = Group::new(a.tcp, da);
            g.add(a, b, dt, &da, &db);
            group = Some(g);
            continue;
        }
        if let Some(g) = group.take() {
            g.flush(&mut out, &mut along_prev);
        }
        let sub = dt / n as f64;
        for k in 0..n {
            let u = (k as f64 + 0.5) / n as f64;
            let pos = a.tcp + travel * u;
            let d = da * (1.0 - u) + db * u;
            let d = d.try_normalize(1e-12).unwrap_or(da);
            push_event(&mut out, &mut along_prev, pos, d, &travel, sub);
        }
    }
    if let Some(g) = group.take() {
        g.flush(&mut out, &mut along_prev);
    }
    Ok(out)
}

/// Accumulate `source` along the trajectories `trajs` (their tool-on intervals) on the scene's
/// samples. Parallel over samples; each sample sums its events in time order, so the result is
/// the same on any number of threads.
///
/// # Errors
/// [`CoatError::Invalid`] for an invalid source, options or trajectory.
pub fn simulate(
    scene: &Scene<'_>,
    source: &SourceModel,
    trajs: &[&Trajectory],
    opts: &SimulationOptions,
) -> Result<Field, CoatError> {
    source.validate()?;
    opts.validate()?;
    let step = opts.step_fraction * source.footprint.scale();
    let mut events = Vec::new();
    for t in trajs {
        events.extend(gun_events(t, step, source.standoff)?);
    }
    Ok(simulate_events(scene, source, &events, opts))
}

/// [`simulate`] over prepared events.
#[must_use]
pub fn simulate_events(
    scene: &Scene<'_>,
    source: &SourceModel,
    events: &[GunEvent],
    opts: &SimulationOptions,
) -> Field {
    let ev = SourceEval::new(source);
    let smp = &scene.samples;
    let eps = opts.occlusion_eps;
    let vis_step2 = (opts.visibility_fraction * source.footprint.scale()).powi(2);
    let half_angle = (source.footprint.support_radius() / source.standoff).atan();
    let z_max = source.max_range * source.standoff;
    let chunks = event_chunks(events);
    let cones: Vec<ChunkCone> = chunks.iter().map(|c| c.cone(half_angle)).collect();
    let values: Vec<f64> = (0..smp.len())
        .into_par_iter()
        .with_min_len(64)
        .map(|i| {
            let p = &smp.points[i];
            let n = &smp.normals[i];
            let start = p + n * eps;
            let face = smp.faces[i].0;
            let mut acc = 0.0;
            // The gun position of the last visibility test and its answer.
            let mut tested: Option<(Point3, bool)> = None;
            for (c, cone) in chunks.iter().zip(&cones) {
                if !cone.may_reach(c, p, z_max) {
                    continue;
                }
                for e in &events[c.range.clone()] {
                    let r = ev.rate(&e.state, p, n);
                    if r <= 0.0 {
                        continue;
                    }
                    if opts.occlusion {
                        let visible = match tested {
                            Some((q, v)) if (e.state.pos - q).norm_squared() <= vis_step2 => v,
                            _ => {
                                let v =
                                    !scene
                                        .bvh
                                        .segment_hits(&start, &e.state.pos, Some(face), eps);
                                tested = Some((e.state.pos, v));
                                v
                            }
                        };
                        if !visible {
                            continue;
                        }
                    }
                    acc += r * e.dt;
                }
            }
            acc
        })
        .collect();
    let on_time: f64 = events.iter().map(|e| e.dt).sum();
    let landed = values.iter().zip(&smp.areas).map(|(v, a)| v * a).sum();
    Field {
        values,
        on_time,
        emitted: on_time * source.strength,
        landed,
        substeps: events.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream of numbers in [-1, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }

        fn vec(&mut self) -> Vector3 {
            Vector3::new(self.next(), self.next(), self.next())
        }
    }

    #[test]
    fn chunk_culling_is_conservative_and_matches_the_angle_form() {
        let mut rng = Lcg(7);
        let (half_angle, z_max) = (0.4, 0.3);
        let mut reached = 0;
        for _ in 0..200 {
            let base = Point3::from(rng.vec() * 0.2);
            let axis = (Vector3::new(0.0, 0.0, -1.0) + rng.vec() * 0.6)
                .try_normalize(1e-9)
                .unwrap_or_else(|| -Vector3::z());
            let events: Vec<GunEvent> = (0..CHUNK)
                .map(|k| {
                    let dir = (axis + rng.vec() * 0.2).try_normalize(1e-9).unwrap_or(axis);
                    let across = any_perpendicular(&dir);
                    GunEvent {
                        state: GunState {
                            pos: base + Vector3::x() * 0.01 * k as f64 + rng.vec() * 0.02,
                            dir,
                            across,
                            along: dir.cross(&across),
                        },
                        dt: 0.01,
                    }
                })
                .collect();
            let c = &event_chunks(&events)[0];
            for _ in 0..200 {
                let p = base + rng.vec() * 0.5;
                let fast = c.may_reach(&p, half_angle, z_max);
                // Some event's cone holds the point: the chunk must not be culled.
                let exact = events.iter().any(|e| {
                    let w = p - e.state.pos;
                    let z = w.dot(&e.state.dir);
                    z > 0.0 && z <= z_max && (z / w.norm()).acos() <= half_angle
                });
                assert!(!exact || fast, "culled a reached point {p:?}");
                reached += usize::from(exact);
                // The trigonometric form of the same bound.
                let w = p - c.centre;
                let d = w.norm();
                if d > c.radius + 1e-9 && w.dot(&c.axis) <= z_max + c.radius {
                    let ang = (w.dot(&c.axis) / d).clamp(-1.0, 1.0).acos();
                    let bound = half_angle + c.spread + (c.radius / d).asin();
                    if (ang - bound).abs() > 1e-9 {
                        assert_eq!(fast, ang <= bound, "{p:?}: {ang} vs {bound}");
                    }
                }
            }
        }
        assert!(
            reached > 100,
            "too few reached points to mean anything: {reached}"
        );
    }
}
