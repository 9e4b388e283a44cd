//! Surfaces of revolution about the z axis, from a profile in the (r, z) half-plane.
//!
//! Every profile sample becomes a ring whose vertex count follows its radius (`≈ 2π r / h`), so
//! the triangles stay near-equilateral from the rim to the axis: a profile end on the axis is a
//! single vertex surrounded by about six triangles, not a pole fan of slivers. Neighbouring rings
//! are stitched with [`zip`]; rings of equal size are staggered by half a step.

use std::f64::consts::{PI, TAU};

use rosi_core::math::Point3;
use rosi_core::mesh::TriMesh;

use crate::builder::{zip, Builder, Ring, RingWalk};

/// Row spacing over tangential spacing of an equilateral-triangle strip.
const ROW: f64 = 0.866_025_403_784_438_6;

/// A piece of the profile: a line or a circular arc in (r, z).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Seg {
    /// The straight line from `a` to `b`.
    Line { a: [f64; 2], b: [f64; 2] },
    /// The arc around `c` of radius `r` from angle `a0` to `a1` (counter-clockwise if
    /// `a1 > a0`).
    Arc {
        c: [f64; 2],
        r: f64,
        a0: f64,
        a1: f64,
    },
}

impl Seg {
    fn at(&self, s: f64) -> [f64; 2] {
        match *self {
            Seg::Line { a, b } => [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])],
            Seg::Arc { c, r, a0, a1 } => {
                let t = a0 + s * (a1 - a0);
                [c[0] + r * t.cos(), c[1] + r * t.sin()]
            }
        }
    }

    fn len(&self) -> f64 {
        match *self {
            Seg::Line { a, b } => (b[0] - a[0]).hypot(b[1] - a[1]),
            Seg::Arc { r, a0, a1, .. } => r * (a1 - a0).abs(),
        }
    }

    /// The fewest subdivisions: arcs turn by at most 90° per step.
    fn min_steps(&self) -> u32 {
        match *self {
            Seg::Line { .. } => 1,
            Seg::Arc { a0, a1, .. } => {
                #[expect(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "≤ 4"
                )]
                let k = ((a1 - a0).abs() / (PI / 2.0)).ceil() as u32;
                k.max(1)
            }
        }
    }

    fn tangent(&self, s: f64) -> [f64; 2] {
        match *self {
            Seg::Line { a, b } => {
                let l = self.len().max(f64::MIN_POSITIVE);
                [(b[0] - a[0]) / l, (b[1] - a[1]) / l]
            }
            Seg::Arc { a0, a1, .. } => {
                let t = a0 + s * (a1 - a0);
                let sg = (a1 - a0).signum();
                [-sg * t.sin(), sg * t.cos()]
            }
        }
    }
}

/// A profile piece with the CAD face id of the surface it sweeps.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Piece {
    pub(crate) seg: Seg,
    pub(crate) cad: u32,
}

/// A profile, traversed counter-clockwise in the (r, z) plane (so the swept normals point out
/// of the enclosed region). An open profile must start and end on the axis (r = 0); a closed one
/// must not touch it.
#[derive(Clone, Debug)]
pub(crate) struct Profile {
    pub(crate) pieces: Vec<Piece>,
    pub(crate) closed: bool,
}

struct Sample {
    r: f64,
    z: f64,
    crease: bool,
}

impl Profile {
    /// The swept area (Pappus), for the first spacing guess.
    fn swept_area(&self) -> f64 {
        let mut a = 0.0;
        for p in &self.pieces {
            let n = 64;
            for i in 0..n {
                let s = (f64::from(i) + 0.5) / f64::from(n);
                a += TAU * p.seg.at(s)[0] * p.seg.len() / f64::from(n);
            }
        }
        a
    }

    /// Samples along the profile at spacing about `h·√3/2` and, per interval, its CAD face id.
    fn samples(&self, h: f64) -> (Vec<Sample>, Vec<u32>) {
        let mut out = Vec::new();
        let mut cads = Vec::new();
        let np = self.pieces.len();
        for (pi, p) in self.pieces.iter().enumerate() {
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "small"
            )]
            let k = ((p.seg.len() / (h * ROW)).round() as u32).max(p.seg.min_steps());
            if pi == 0 {
                let [r, z] = p.seg.at(0.0);
                let crease = self.closed && is_crease(&self.pieces[np - 1].seg, &p.seg);
                out.push(Sample { r, z, crease });
            }
            for i in 1..=k {
                let [r, z] = p.seg.at(f64::from(i) / f64::from(k));
                let crease = if i < k {
                    false
                } else if pi + 1 < np {
                    is_crease(&p.seg, &self.pieces[pi + 1].seg)
                } else {
                    self.closed && is_crease(&p.seg, &self.pieces[0].seg)
                };
                out.push(Sample { r, z, crease });
                cads.push(p.cad);
            }
        }
        if self.closed {
            // The last sample repeats the first; the closing interval keeps its CAD face.
            out.pop();
        }
        (out, cads)
    }

    fn ring_size(r: f64, h: f64) -> u32 {
        if r <= 1e-9 {
            1
        } else {
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "small"
            )]
            let n = (TAU * r / h).round() as u32;
            n.max(3)
        }
    }

    /// The triangle count at spacing `h` (without building).
    pub(crate) fn count(&self, h: f64) -> usize {
        let (s, _) = self.samples(h);
        let steps: Vec<usize> = s
            .iter()
            .map(|x| match Self::ring_size(x.r, h) {
                1 => 0,
                n => n as usize,
            })
            .collect();
        let mut c: usize = steps.windows(2).map(|w| w[0] + w[1]).sum();
        if self.closed {
            c += steps[0] + steps[steps.len() - 1];
        }
        c
    }

    /// A first spacing guess for `target` triangles.
    pub(crate) fn guess(&self, target: usize) -> f64 {
        #[expect(
            clippy::cast_precision_loss,
            reason = "triangle counts are far below 2⁵²"
        )]
        let t = target.max(1) as f64;
        (4.0 * self.swept_area() / (3f64.sqrt() * t)).sqrt()
    }

    /// Sweep the profile at spacing `h`.
    pub(crate) fn build(&self, h: f64) -> TriMesh {
        let (samples, cads) = self.samples(h);
        let mut b = Builder::with_capacity(self.count(h));
        let mut rings = Vec::with_capacity(samples.len());
        for (k, s) in samples.iter().enumerate() {
            let n = Self::ring_size(s.r, h);
            let phase = if k % 2 == 1 { PI / f64::from(n) } else { 0.0 };
            let first = if n == 1 {
                b.vertex(Point3::new(0.0, 0.0, s.z))
            } else {
                let first = b.vertex(on_ring(s.r, s.z, phase));
                for i in 1..n {
                    let t = phase + TAU * f64::from(i) / f64::from(n);
                    b.vertex(on_ring(s.r, s.z, t));
                }
                if s.crease {
                    for i in 0..n {
                        b.feature(first + i, first + (i + 1) % n);
                    }
                }
                first
            };
            rings.push(Ring { first, n, phase });
        }
        let m = rings.len();
        let strips = if self.closed { m } else { m - 1 };
        for k in 0..strips {
            let (ra, rb) = (rings[k], rings[(k + 1) % m]);
            let start = if ra.n == 1 { rb.phase } else { ra.phase };
            let wa = RingWalk::near(ra, start);
            let wb = RingWalk::near(rb, start);
            zip(&mut b, &wa, &wb, cads[k]);
        }
        b.finish()
    }
}

fn on_ring(r: f64, z: f64, t: f64) -> Point3 {
    Point3::new(r * t.cos(), r * t.sin(), z)
}

/// Whether the profile turns by more than 1° between `a`'s end and `b`'s start.
fn is_crease(a: &Seg, b: &Seg) -> bool {
    let ta = a.tangent(1.0);
    let tb = b.tangent(0.0);
    ta[0] * tb[0] + ta[1] * tb[1] < 1f64.to_radians().cos()
}
