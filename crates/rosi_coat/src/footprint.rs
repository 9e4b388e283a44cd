//! Static spray footprints: the deposition-rate pattern on the reference plane, the plane normal
//! to the spray axis at the stand-off distance (coating.md §4.1).
//!
//! Every footprint is a *density*: its integral over the reference plane is 1, so the rate is
//! `strength · density(x, y)` (see [`crate::SourceModel`]). Coordinates: `x` across the travel
//! direction, `y` along it, metres, origin on the spray axis.

use serde::{Deserialize, Serialize};

use crate::CoatError;

/// The shape of a spray (or hot-air) pattern on the reference plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Footprint {
    /// Circular Gaussian `q(r) ∝ exp(−r²/(2σ²))`, cut off at `cutoff · σ` (the flux beyond is
    /// `exp(−cutoff²/2)` of the total: 0.034 % for the default 4). RoSi3D ties σ to the tool
    /// effect radius by **r = 2σ** (the rate at r is e⁻² = 13.5 % of the peak, 86.5 % of the
    /// flux lands inside r), see [`Footprint::gaussian_for_radius`].
    Gaussian {
        /// Standard deviation σ, metres.
        sigma: f64,
        /// Cut-off radius in multiples of σ (default 4).
        cutoff: f64,
    },
    /// Circular β distribution (Balkan & Arikan): `q(r) ∝ (1 − r²/R²)^(β−1)` for `r ≤ R`.
    Beta {
        /// Pattern radius R, metres.
        radius: f64,
        /// Shape exponent β ≥ 1 (β = 2: parabolic).
        beta: f64,
    },
    /// Elliptical double-β (Wu & Tang eq. 2): `q ∝ (1 − x²/a²)^(β1−1) ·
    /// [1 − y²/(b²(1 − x²/a²))]^(β2−1)` inside the ellipse; the major semi-axis `a` lies across
    /// the travel direction (a flat fan sprayed sideways, the usual set-up).
    DoubleBeta {
        /// Semi-axis across the travel direction, metres.
        a: f64,
        /// Semi-axis along the travel direction, metres.
        b: f64,
        /// Exponent of the across section (≥ 1).
        beta1: f64,
        /// Exponent of the along section (≥ 1).
        beta2: f64,
    },
}

impl Footprint {
    /// The Gaussian of the project's rule r = 2σ for a tool effect radius `r`, cut off at 4σ.
    #[must_use]
    pub fn gaussian_for_radius(r: f64) -> Self {
        Self::Gaussian {
            sigma: r / 2.0,
            cutoff: 4.0,
        }
    }

    /// Check the parameters (finite, positive, exponents ≥ 1).
    ///
    /// # Errors
    /// [`CoatError::Invalid`] naming the bad field.
    pub fn validate(&self) -> Result<(), CoatError> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(CoatError::Invalid(format!(
                    "footprint {name} must be finite and > 0, got {v}"
                )))
            }
        };
        let exp = |name: &str, v: f64| {
            if v.is_finite() && v >= 1.0 {
                Ok(())
            } else {
                Err(CoatError::Invalid(format!(
                    "footprint {name} must be finite and ≥ 1, got {v}"
                )))
            }
        };
        match *self {
            Self::Gaussian { sigma, cutoff } => {
                pos("sigma", sigma)?;
                pos("cutoff", cutoff)
            }
            Self::Beta { radius, beta } => {
                pos("radius", radius)?;
                exp("beta", beta)
            }
            Self::DoubleBeta { a, b, beta1, beta2 } => {
                pos("a", a)?;
                pos("b", b)?;
                exp("beta1", beta1)?;
                exp("beta2", beta2)
            }
        }
    }

    /// The radius of the circle on the reference plane outside which the density is zero.
    #[must_use]
    pub fn support_radius(&self) -> f64 {
        match *self {
            Self::Gaussian { sigma, cutoff } => sigma * cutoff,
            Self::Beta { radius, .. } => radius,
            Self::DoubleBeta { a, b, .. } => a.max(b),
        }
    }

    /// A length that sets the resolution the simulation needs: σ for the Gaussian, R/2 for the
    /// β footprint, min(a, b)/2 for the double β. Time steps and sample spacings are fractions of
    /// it (see [`crate::SimulationOptions`]).
    #[must_use]
    pub fn scale(&self) -> f64 {
        match *self {
            Self::Gaussian { sigma, .. } => sigma,
            Self::Beta { radius, .. } => radius / 2.0,
            Self::DoubleBeta { a, b, .. } => a.min(b) / 2.0,
        }
    }

    /// The normalising factor: the density is `norm · shape(x, y)`.
    fn norm(&self) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Self::Gaussian { sigma, .. } => 1.0 / (2.0 * PI * sigma * sigma),
            // ∫ (1 − r²/R²)^(β−1) dA = πR²/β.
            Self::Beta { radius, beta } => beta / (PI * radius * radius),
            // ∫∫ = a·b·B(½, β2)·B(½, β1 + ½) (substitute y = b·√(1 − x²/a²)·u).
            Self::DoubleBeta { a, b, beta1, beta2 } => {
                1.0 / (a * b * beta_fn(0.5, beta2) * beta_fn(0.5, beta1 + 0.5))
            }
        }
    }

    /// A footprint prepared for fast evaluation.
    #[must_use]
    pub fn evaluator(&self) -> FootprintEval {
        FootprintEval {
            fp: *self,
            norm: self.norm(),
            r2: self.support_radius().powi(2),
        }
    }

    /// The density at `(x, y)` (1/m²), `x` across the travel, `y` along it.
    #[must_use]
    pub fn density(&self, x: f64, y: f64) -> f64 {
        self.evaluator().density(x, y)
    }

    /// The cross profile of an infinitely long straight stroke: `∫ density(x, y) dy` (1/m), in
    /// closed form.
    #[must_use]
    pub fn cross_profile(&self, x: f64) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Self::Gaussian { sigma, cutoff } => {
                if x.abs() > sigma * cutoff {
                    return 0.0;
                }
                // The cut-off disc: integrate the Gaussian over the chord only.
                let half = ((sigma * cutoff).powi(2) - x * x).max(0.0).sqrt();
                let g = (-x * x / (2.0 * sigma * sigma)).exp() / ((2.0 * PI).sqrt() * sigma);
                g * erf(half / (std::f64::consts::SQRT_2 * sigma))
            }
            Self::Beta { radius, beta } => {
                let s = 1.0 - x * x / (radius * radius);
                if s <= 0.0 {
                    return 0.0;
                }
                beta / (PI * radius) * beta_fn(0.5, beta) * s.powf(beta - 0.5)
            }
            Self::DoubleBeta { a, b, beta1, beta2 } => {
                let s = 1.0 - x * x / (a * a);
                if s <= 0.0 {
                    return 0.0;
                }
                self.norm() * b * beta_fn(0.5, beta2) * s.powf(beta1 - 0.5)
            }
        }
    }

    /// The along-travel profile `∫ density(x, y) dx` (1/m): what a dense raster of strokes sees
    /// near the end of its strokes. Numeric (midpoint rule, 512 intervals over the support).
    #[must_use]
    pub fn along_profile(&self, y: f64) -> f64 {
        let ev = self.evaluator();
        let r = self.support_radius();
        let n = 512;
        let h = 2.0 * r / f64::from(n);
        (0..n)
            .map(|i| ev.density(-r + (f64::from(i) + 0.5) * h, y))
            .sum::<f64>()
            * h
    }
}

/// A [`Footprint`] with its normalisation precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootprintEval {
    fp: Footprint,
    norm: f64,
    r2: f64,
}

impl FootprintEval {
    /// The density at `(x, y)` (1/m²), `x` across the travel, `y` along it; 0 outside the support.
    #[inline]
    #[must_use]
    pub fn density(&self, x: f64, y: f64) -> f64 {
        let rr = x * x + y * y;
        if rr > self.r2 {
            return 0.0;
        }
        match self.fp {
            Footprint::Gaussian { sigma, .. } => self.norm * (-rr / (2.0 * sigma * sigma)).exp(),
            Footprint::Beta { radius, beta } => {
                let s = 1.0 - rr / (radius * radius);
                if s <= 0.0 {
                    0.0
                } else {
                    self.norm * pow_shape(s, beta - 1.0)
                }
            }
            Footprint::DoubleBeta { a, b, beta1, beta2 } => {
                let sx = 1.0 - x * x / (a * a);
                if sx <= 0.0 {
                    return 0.0;
                }
                let sy = 1.0 - y * y / (b * b * sx);
                if sy <= 0.0 {
                    return 0.0;
                }
                self.norm * pow_shape(sx, beta1 - 1.0) * pow_shape(sy, beta2 - 1.0)
            }
        }
    }

    /// The squared support radius on the reference plane.
    #[inline]
    #[must_use]
    pub fn support_radius_sq(&self) -> f64 {
        self.r2
    }
}

/// `s^e` with a fast path for the common integer exponents 0 and 1.
#[inline]
fn pow_shape(s: f64, e: f64) -> f64 {
    if e == 0.0 {
        1.0
    } else if e == 1.0 {
        s
    } else {
        s.powf(e)
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms; relative error about 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The Euler beta function B(p, q) = Γ(p)Γ(q)/Γ(p+q).
#[must_use]
pub fn beta_fn(p: f64, q: f64) -> f64 {
    (ln_gamma(p) + ln_gamma(q) - ln_gamma(p + q)).exp()
}

/// The error function: its Maclaurin series below 2, the continued fraction of erfc above
/// (absolute error below 1e-14).
#[must_use]
pub fn erf(x: f64) -> f64 {
    let ax = x.abs();
    let v = if ax < 2.0 {
        // erf x = 2/√π Σ (−1)ⁿ x^(2n+1) / (n! (2n+1)).
        let mut term = ax;
        let mut sum = ax;
        let x2 = ax * ax;
        let mut n = 0.0_f64;
        while term.abs() > 1e-17 * sum.abs() && n < 200.0 {
            n += 1.0;
            term *= -x2 / n;
            sum += term / (2.0 * n + 1.0);
        }
        2.0 / std::f64::consts::PI.sqrt() * sum
    } else {
        // erfc x = e^(−x²)/√π · 1/(x + (1/2)/(x + (2/2)/(x + (3/2)/(x + …)))), evaluated backwards.
        let mut k = ax;
        for n in (1..=60).rev() {
            k = ax + f64::from(n) / 2.0 / k;
        }
        1.0 - (-ax * ax).exp() / (std::f64::consts::PI.sqrt() * k)
    };
    v.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integral of the density over a fine grid covering the support.
    fn integral(fp: &Footprint) -> f64 {
        let r = fp.support_radius();
        let n = 800;
        let h = 2.0 * r / f64::from(n);
        let ev = fp.evaluator();
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = -r + (f64::from(i) + 0.5) * h;
                let y = -r + (f64::from(j) + 0.5) * h;
                s += ev.density(x, y);
            }
        }
        s * h * h
    }

    #[test]
    fn densities_integrate_to_one() {
        for fp in [
            Footprint::Gaussian {
                sigma: 0.025,
                cutoff: 6.0,
            },
            Footprint::Beta {
                radius: 0.05,
                beta: 2.0,
            },
            Footprint::Beta {
                radius: 0.05,
                beta: 3.5,
            },
            Footprint::DoubleBeta {
                a: 0.15,
                b: 0.03,
                beta1: 2.0,
                beta2: 2.0,
            },
            Footprint::DoubleBeta {
                a: 0.10,
                b: 0.04,
                beta1: 3.0,
                beta2: 1.5,
            },
        ] {
            fp.validate().unwrap();
            let i = integral(&fp);
            assert!((i - 1.0).abs() < 2e-3, "{fp:?}: {i}");
        }
    }

    #[test]
    fn cross_profiles_match_numeric_integration() {
        for fp in [
            Footprint::gaussian_for_radius(0.05),
            Footprint::Beta {
                radius: 0.05,
                beta: 2.5,
            },
            Footprint::DoubleBeta {
                a: 0.12,
                b: 0.03,
                beta1: 2.0,
                beta2: 3.0,
            },
        ] {
            let ev = fp.evaluator();
            let r = fp.support_radius();
            for x in [0.0, 0.01, 0.02, 0.045] {
                let n = 4000;
                let h = 2.0 * r / f64::from(n);
                let num: f64 = (0..n)
                    .map(|i| ev.density(x, -r + (f64::from(i) + 0.5) * h))
                    .sum::<f64>()
                    * h;
                let cf = fp.cross_profile(x);
                assert!(
                    (num - cf).abs() < 1e-3 * fp.cross_profile(0.0),
                    "{fp:?} x={x}: {num} vs {cf}"
                );
            }
        }
    }

    #[test]
    fn double_beta_with_equal_axes_and_beta_two_is_the_parabolic_beta() {
        let e = Footprint::DoubleBeta {
            a: 0.05,
            b: 0.05,
            beta1: 2.0,
            beta2: 2.0,
        };
        let c = Footprint::Beta {
            radius: 0.05,
            beta: 2.0,
        };
        for (x, y) in [(0.0, 0.0), (0.01, 0.02), (0.03, -0.02), (0.049, 0.0)] {
            assert!((e.density(x, y) - c.density(x, y)).abs() < 1e-9 * c.density(0.0, 0.0));
        }
    }

    #[test]
    fn special_functions() {
        assert!((beta_fn(0.5, 0.5) - std::f64::consts::PI).abs() < 1e-12);
        assert!((beta_fn(2.0, 3.0) - 1.0 / 12.0).abs() < 1e-14);
        assert!((erf(0.5) - 0.520_499_877_813_046_5).abs() < 1e-13);
        assert!((erf(-1.5) + 0.966_105_146_475_310_7).abs() < 1e-13);
        assert!((erf(3.5) - 0.999_999_256_901_627_6).abs() < 1e-14);
        assert!((erf(2.0) - 0.995_322_265_018_952_7).abs() < 1e-14);
        assert!((erf(1.999_999) - 0.995_322_244_351_926_1).abs() < 1e-14);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let e = Footprint::Beta {
            radius: 0.05,
            beta: 0.5,
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("beta"), "{e}");
    }
}
