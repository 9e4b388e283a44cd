//! Reference trajectories for tests, benchmarks and demonstrations until the motion stage
//! delivers real ones: concentric rings over the built-in demonstrator (`rosi_shapes`, base at
//! z = 0, axis z) at constant surface spacing along its profile, the tool at stand-off along the
//! surface normal, at constant TCP speed.

use rosi_core::math::{Point3, Vector3};
use rosi_core::path::{Trajectory, TrajectorySample};
use rosi_shapes::dims;

/// A point of the demonstrator's profile (radius, height) and its unit normal (radial, z), at arc
/// length `l` from the apex; beyond the bottom edge the rim line continues downwards.
#[must_use]
pub fn demonstrator_profile(l: f64) -> ([f64; 2], [f64; 2]) {
    let r = dims::DEMONSTRATOR_DIAMETER / 2.0;
    let t = dims::DEMONSTRATOR_DISC_THICKNESS;
    let f = dims::DEMONSTRATOR_EDGE_RADIUS;
    let a = dims::DEMONSTRATOR_DOME_DIAMETER / 2.0;
    let hd = dims::DEMONSTRATOR_DOME_HEIGHT;
    let rho = (a * a + hd * hd) / (2.0 * hd);
    let zc = t + hd - rho;
    let th_max = ((t - zc) / rho).acos();
    let l1 = rho * th_max;
    let l2 = l1 + (r - f - a);
    let l3 = l2 + f * std::f64::consts::FRAC_PI_2;
    if l <= l1 {
        let th = l / rho;
        ([rho * th.sin(), zc + rho * th.cos()], [th.sin(), th.cos()])
    } else if l <= l2 {
        ([a + (l - l1), t], [0.0, 1.0])
    } else if l <= l3 {
        let phi = std::f64::consts::FRAC_PI_2 - (l - l2) / f;
        (
            [r - f + f * phi.cos(), t - f + f * phi.sin()],
            [phi.cos(), phi.sin()],
        )
    } else {
        ([r, t - f - (l - l3)], [1.0, 0.0])
    }
}

/// The profile length from the apex to the bottom edge, metres.
#[must_use]
pub fn demonstrator_profile_length() -> f64 {
    let r = dims::DEMONSTRATOR_DIAMETER / 2.0;
    let t = dims::DEMONSTRATOR_DISC_THICKNESS;
    let f = dims::DEMONSTRATOR_EDGE_RADIUS;
    let a = dims::DEMONSTRATOR_DOME_DIAMETER / 2.0;
    let hd = dims::DEMONSTRATOR_DOME_HEIGHT;
    let rho = (a * a + hd * hd) / (2.0 * hd);
    let zc = t + hd - rho;
    rho * ((t - zc) / rho).acos() + (r - f - a) + f * std::f64::consts::FRAC_PI_2 + (t - f)
}

/// Concentric rings over the demonstrator: ring k at profile arc length `(k + ½)·spacing`, up to
/// `extension` past the bottom edge; the TCP `standoff` out along the normal, spray axis along
/// the inverted normal, `segments` chords per ring, the tool off (1 s) between rings. `lift` is
/// added to every z (the part's height in the cell).
///
/// `speed` is the speed of the **aim point on the surface**, not of the TCP: over the dome
/// (curvature radius 122 mm, stand-off 150 mm) the TCP then runs (ρ + h)/ρ ≈ 2.2 times faster.
/// At constant TCP speed the dome would get about 2.2 times the film of the flat annulus.
#[must_use]
pub fn demonstrator_rings(
    spacing: f64,
    standoff: f64,
    speed: f64,
    extension: f64,
    segments: usize,
    lift: f64,
) -> Trajectory {
    let total = demonstrator_profile_length() + extension;
    let mut samples = Vec::new();
    let mut t = 0.0;
    let mut k = 0;
    let segments = segments.max(8);
    while (k as f64 + 0.5) * spacing <= total {
        let l = (k as f64 + 0.5) * spacing;
        let ([r, z], [nr, nz]) = demonstrator_profile(l);
        let rt = r + standoff * nr;
        let zt = z + standoff * nz + lift;
        if k > 0 {
            t += 1.0;
        }
        let mut prev: Option<Point3> = None;
        let chord = std::f64::consts::TAU * r / segments as f64;
        for i in 0..=segments {
            let psi = std::f64::consts::TAU * i as f64 / segments as f64;
            let (s, c) = psi.sin_cos();
            let tcp = Point3::new(rt * c, rt * s, zt);
            if prev.is_some() {
                t += chord / speed;
            }
            prev = Some(tcp);
            samples.push(TrajectorySample {
                t,
                tcp,
                dir: -Vector3::new(nr * c, nr * s, nz),
                tool_on: i < segments,
            });
        }
        k += 1;
    }
    Trajectory {
        task: "T_ROB1".into(),
        samples,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_is_continuous_with_unit_normals() {
        let n = 2000;
        let len = demonstrator_profile_length();
        let mut prev = demonstrator_profile(0.0).0;
        for i in 1..=n {
            let l = len * f64::from(i) / f64::from(n);
            let (p, nn) = demonstrator_profile(l);
            let step = ((p[0] - prev[0]).powi(2) + (p[1] - prev[1]).powi(2)).sqrt();
            assert!(step <= len / f64::from(n) + 1e-9, "gap at {l}");
            assert!((nn[0].hypot(nn[1]) - 1.0).abs() < 1e-12);
            prev = p;
        }
        let end = demonstrator_profile(len).0;
        assert!(
            (end[0] - 0.2).abs() < 1e-12 && end[1].abs() < 1e-12,
            "{end:?}"
        );
    }
}
