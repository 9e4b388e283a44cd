//! Closed-form cases: a straight stroke over a plane gives the Gaussian cross profile; parallel
//! strokes give the analytic sum of Gaussians (the ripple); a tilted or farther plane follows
//! the cosine and inverse-square laws; faces turned away and shadowed faces get nothing.

use rosi_coat::{simulate, Footprint, Scene, SimulationOptions, SprayGun};
use rosi_core::math::{Point3, Rotation3, Vector3};

use crate::util::{plane, strokes};

const H: f64 = 0.15;
const V: f64 = 0.2;
const SIGMA: f64 = 0.025;

fn gun() -> SprayGun {
    SprayGun {
        footprint: Footprint::gaussian_for_radius(2.0 * SIGMA),
        standoff: H,
        ..SprayGun::default()
    }
}

/// Samples with |x| < 0.05 (far from the stroke ends): (y, value).
fn centre_strip(scene: &Scene<'_>, values: &[f64]) -> Vec<(f64, f64, f64)> {
    (0..scene.samples.len())
        .filter(|&i| scene.samples.points[i].x.abs() < 0.05)
        .map(|i| (scene.samples.points[i].y, values[i], scene.samples.areas[i]))
        .collect()
}

#[test]
fn straight_stroke_gives_the_gaussian_cross_profile() {
    let mesh = plane((-0.1, 0.1), (-0.12, 0.12), 0.004, |p| p);
    let opts = SimulationOptions::default();
    let g = gun();
    let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
    let traj = strokes(
        &[(Point3::new(-0.35, 0.0, H), Point3::new(0.35, 0.0, H))],
        V,
        -Vector3::z(),
    );
    let field = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
    let strip = centre_strip(&scene, &field.values);
    let s = g.film_volume_rate();
    // Every sample against the closed form S/v · g(y).
    let peak = s / V * g.footprint.cross_profile(0.0);
    for &(y, t, _) in &strip {
        let want = s / V * g.footprint.cross_profile(y);
        assert!((t - want).abs() < 1e-3 * peak, "y={y}: {t} vs {want}");
    }
    // Peak and σ (second moment) to 1 %.
    let got_peak = strip.iter().map(|x| x.1).fold(0.0, f64::max);
    let near: f64 = strip
        .iter()
        .map(|x| (x.0, x.1))
        .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
        .map(|x| s / V * g.footprint.cross_profile(x.0))
        .unwrap();
    assert!(
        (got_peak - near).abs() < 0.01 * peak,
        "{got_peak} vs {near}"
    );
    assert!(
        (got_peak - peak).abs() < 0.01 * peak,
        "{got_peak} vs {peak}"
    );
    let (m0, m2) = strip.iter().fold((0.0, 0.0), |(a, b), x| {
        (a + x.1 * x.2, b + x.1 * x.2 * x.0 * x.0)
    });
    let sigma = (m2 / m0).sqrt();
    assert!((sigma - SIGMA).abs() < 0.01 * SIGMA, "σ = {sigma}");
    // Conservation: what landed per metre of stroke equals S/v (the footprint lies on the
    // plate across the stroke; the plate is 0.2 m long, the stroke ends far outside it).
    let landed_per_m: f64 = (0..scene.samples.len())
        .map(|i| field.values[i] * scene.samples.areas[i])
        .sum::<f64>()
        / 0.2;
    assert!(
        (landed_per_m / (s / V) - 1.0).abs() < 0.01,
        "{landed_per_m}"
    );
}

#[test]
fn parallel_strokes_give_the_analytic_ripple() {
    let mesh = plane((-0.1, 0.1), (-0.12, 0.12), 0.004, |p| p);
    let opts = SimulationOptions::default();
    let g = gun();
    let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
    let s = 0.06;
    let ys: Vec<f64> = (-4..=4).map(|k| f64::from(k) * s).collect();
    let lines: Vec<_> = ys
        .iter()
        .map(|&y| (Point3::new(-0.35, y, H), Point3::new(0.35, y, H)))
        .collect();
    let traj = strokes(&lines, V, -Vector3::z());
    let field = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
    let strip = centre_strip(&scene, &field.values);
    let rate = g.film_volume_rate();
    let analytic = |y: f64| {
        ys.iter()
            .map(|&c| rate / V * g.footprint.cross_profile(y - c))
            .sum::<f64>()
    };
    let nominal = rate / (V * s);
    for &(y, t, _) in &strip {
        assert!(
            (t - analytic(y)).abs() < 1e-3 * nominal,
            "y={y}: {t} vs {}",
            analytic(y)
        );
    }
    // The ripple in the middle (|y| < 0.06): max − min against the analytic sum, and the
    // Poisson-sum estimate 2·exp(−2π²σ²/s²) of the relative amplitude (half of max − min).
    let mid: Vec<f64> = strip
        .iter()
        .filter(|x| x.0.abs() < 0.06)
        .map(|x| x.1)
        .collect();
    let (lo, hi) = mid
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
    let (alo, ahi) = (analytic(s / 2.0), analytic(0.0));
    assert!(
        ((hi - lo) - (ahi - alo)).abs() < 0.05 * (ahi - alo),
        "{lo} {hi} vs {alo} {ahi}"
    );
    let amp = 2.0 * (-2.0 * std::f64::consts::PI.powi(2) * SIGMA * SIGMA / (s * s)).exp();
    let rel = (ahi - alo) / (ahi + alo);
    assert!((rel - amp).abs() < 0.02 * amp, "{rel} vs {amp}");
    assert!((0.5 * (ahi + alo) / nominal - 1.0).abs() < 1e-3);
}

/// Film across an endless stroke at height h over a plane tilted by φ about the stroke
/// direction, at in-plane distance u from the foot line: S/v · g(u cosφ · h/z) · h² cosφ / z²
/// with z = h − u sinφ (derivation: the gun line is h·cosφ from the plane, so −n·w = h cosφ;
/// the reference-plane coordinate scales by h/z; the along-track integral gives z/h).
fn tilted(g: &SprayGun, phi: f64, u: f64) -> f64 {
    let z = H - u * phi.sin();
    g.film_volume_rate() / V * g.footprint.cross_profile(u * phi.cos() * H / z) * H * H * phi.cos()
        / (z * z)
}

#[test]
fn tilted_plane_follows_the_cosine_and_inverse_square_laws() {
    let g = gun();
    let opts = SimulationOptions::default();
    for phi_deg in [0.0_f64, 30.0, 50.0] {
        let phi = phi_deg.to_radians();
        let rot = Rotation3::from_axis_angle(&Vector3::x_axis(), phi);
        let mesh = plane((-0.1, 0.1), (-0.1, 0.1), 0.004, |p| rot * p);
        let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
        let traj = strokes(
            &[(Point3::new(-0.4, 0.0, H), Point3::new(0.4, 0.0, H))],
            V,
            -Vector3::z(),
        );
        let field = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
        let peak = tilted(&g, phi, 0.0);
        let mut checked = 0;
        for i in 0..scene.samples.len() {
            let p = scene.samples.points[i];
            if p.x.abs() > 0.05 {
                continue;
            }
            // In-plane coordinate across the stroke.
            let u = (rot.inverse() * p).y;
            let want = tilted(&g, phi, u);
            let got = field.values[i];
            assert!(
                (got - want).abs() < 0.01 * peak,
                "φ={phi_deg}° u={u:.4}: {got} vs {want}"
            );
            checked += 1;
        }
        assert!(checked > 500);
        // The cosine law at the foot line.
        let foot = tilted(&g, phi, 0.0) / tilted(&g, 0.0, 0.0);
        assert!((foot - phi.cos()).abs() < 1e-12);
    }
    // Inverse square: a parallel plate 1.3 h away gets S/v · g(y h/d) · h/d.
    let d = 1.3 * H;
    let mesh = plane((-0.1, 0.1), (-0.14, 0.14), 0.004, |p| p);
    let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
    let traj = strokes(
        &[(Point3::new(-0.4, 0.0, d), Point3::new(0.4, 0.0, d))],
        V,
        -Vector3::z(),
    );
    let field = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
    let peak = g.film_volume_rate() / V * g.footprint.cross_profile(0.0) * H / d;
    for (y, t, _) in centre_strip(&scene, &field.values) {
        let want = g.film_volume_rate() / V * g.footprint.cross_profile(y * H / d) * H / d;
        assert!((t - want).abs() < 0.005 * peak, "y={y}: {t} vs {want}");
    }
}

#[test]
fn faces_turned_away_and_shadowed_faces_get_nothing() {
    let g = gun();
    let opts = SimulationOptions::default();
    // Two plates: the upper one (z = 0) wide, the lower one (z = −0.05) small and right below;
    // plus the lower plate's normal flipped in a second run.
    let mut mesh = plane((-0.15, 0.15), (-0.15, 0.15), 0.01, |p| p);
    let lower = plane((-0.03, 0.03), (-0.03, 0.03), 0.005, |p| {
        p + Vector3::new(0.0, 0.0, -0.05)
    });
    let upper_faces = mesh.face_count();
    mesh.append(&lower);
    let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
    let traj = strokes(
        &[(Point3::new(-0.3, 0.0, H), Point3::new(0.3, 0.0, H))],
        V,
        -Vector3::z(),
    );
    let field = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
    let fv = field.face_values(&scene.samples);
    assert!(fv[..upper_faces].iter().any(|v| *v > 1e-6));
    assert!(
        fv[upper_faces..].iter().all(|v| *v == 0.0),
        "shadowed plate painted"
    );
    // Without occlusion the lower plate would be painted.
    let no_occ = SimulationOptions {
        occlusion: false,
        ..opts
    };
    let f2 = simulate(&scene, &g.source(), &[&traj], &no_occ).unwrap();
    assert!(f2.face_values(&scene.samples)[upper_faces..]
        .iter()
        .all(|v| *v > 1e-6));
    // A plate facing away from the gun.
    let away = plane((-0.1, 0.1), (-0.1, 0.1), 0.01, |p| {
        Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI) * p
    });
    let scene = Scene::new(&away, g.footprint.scale(), &opts);
    let f3 = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
    assert!(f3.values.iter().all(|v| *v == 0.0));
    assert_eq!(f3.landed, 0.0);
}

#[test]
fn tool_off_intervals_and_bad_trajectories() {
    let g = gun();
    let opts = SimulationOptions::default();
    let mesh = plane((-0.1, 0.1), (-0.1, 0.1), 0.01, |p| p);
    let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
    let mut traj = strokes(
        &[(Point3::new(-0.3, 0.0, H), Point3::new(0.3, 0.0, H))],
        V,
        -Vector3::z(),
    );
    traj.samples[0].tool_on = false;
    let f = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
    assert_eq!(f.on_time, 0.0);
    assert!(f.values.iter().all(|v| *v == 0.0));
    traj.samples[1].t = -1.0;
    let e = simulate(&scene, &g.source(), &[&traj], &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("backwards") && e.contains("sample 1"), "{e}");
    traj.samples[1].dir = Vector3::zeros();
    let e = simulate(&scene, &g.source(), &[&traj], &opts)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sample 1"), "{e}");
}

/// The film on the centre line of one stroke around a convex cylinder of radius `rho` (axis y,
/// stroke in the x-z plane, TCP on the circle of radius ρ + h aiming at the axis, its TCP speed
/// `tcp_speed`), in |θ| < 0.4 rad, far from the stroke ends: (min, max).
fn cylinder_centre_film(rho: f64, tcp_speed: f64) -> (f64, f64) {
    // Unrolled grid x = ρθ, mapped onto the cylinder (outward normals: +z at θ = 0).
    let mesh = plane((-0.12, 0.12), (-0.03, 0.03), 0.003, |p| {
        let th = p.x / rho;
        Point3::new(rho * th.sin(), p.y, rho * th.cos())
    });
    let opts = SimulationOptions::default();
    let g = gun();
    let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
    let r = rho + H;
    let n = 240;
    let th_max = 1.3_f64;
    let mut samples = Vec::new();
    for k in 0..=n {
        let th = -th_max + 2.0 * th_max * f64::from(k) / f64::from(n);
        let radial = Vector3::new(th.sin(), 0.0, th.cos());
        samples.push(rosi_core::path::TrajectorySample {
            t: (th + th_max) * r / tcp_speed,
            tcp: Point3::origin() + radial * r,
            dir: -radial,
            tool_on: k < n,
        });
    }
    let traj = rosi_core::path::Trajectory {
        task: "T_ROB1".into(),
        samples,
    };
    let field = simulate(&scene, &g.source(), &[&traj], &opts).unwrap();
    (0..scene.samples.len())
        .filter(|&i| {
            let p = scene.samples.points[i];
            p.y.abs() < 0.003 && p.x.atan2(p.z).abs() < 0.4
        })
        .map(|i| field.values[i])
        .fold((f64::INFINITY, 0.0), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

#[test]
fn stroke_over_a_cylinder_at_the_aim_point_speed_gives_the_flat_film() {
    // The aim point moves at v·ρ/(ρ + h) when the TCP moves at v: the motion planner scales
    // the TCP speed by (ρ + h)/ρ (SpeedRef::ProcessScaled) so that the aim point moves at the
    // process speed. Then the film on the stroke's centre line is the flat peak S/v · g(0)
    // within 5 % (measured: −3.5 % at ρ = 4σ, −1.4 % at ρ = 8σ; part of it is the samples'
    // distance from the centre line).
    let g = gun();
    let flat_peak = g.film_volume_rate() / V * g.footprint.cross_profile(0.0);
    for rho in [0.1, 0.2] {
        let (lo, hi) = cylinder_centre_film(rho, V * (rho + H) / rho);
        for v in [lo, hi] {
            assert!(
                (v / flat_peak - 1.0).abs() < 0.05,
                "ρ = {rho}: centre film {v} vs flat {flat_peak}"
            );
        }
        // At the plain TCP speed the film is (ρ + h)/ρ times too thick.
        let (lo, _) = cylinder_centre_film(rho, V);
        let ratio = lo / flat_peak;
        assert!(
            (ratio / ((rho + H) / rho) - 1.0).abs() < 0.04,
            "ρ = {rho}: {ratio}"
        );
    }
}

#[test]
fn densely_sampled_strokes_give_the_same_film_from_fewer_events() {
    // Regression: every trajectory interval was at least one sub-step, so a trajectory sampled
    // every millimetre (as motion planning writes it) cost ten times the events it needs.
    // Short intervals are merged keeping their time-weighted centre, also where the speed
    // changes within the merged span.
    let mesh = plane((-0.1, 0.1), (-0.12, 0.12), 0.004, |p| p);
    let opts = SimulationOptions::default();
    let g = gun();
    let scene = Scene::new(&mesh, g.footprint.scale(), &opts);
    let (a, b) = (Point3::new(-0.35, 0.0, H), Point3::new(0.35, 0.0, H));
    let coarse = strokes(&[(a, b)], V, -Vector3::z());
    // The same line every 1 mm, the speed alternating between 0.5 V and 1.5 V from interval to
    // interval.
    let n = 700;
    let mut samples = Vec::with_capacity(n + 1);
    let mut t = 0.0;
    for i in 0..=n {
        let u = i as f64 / n as f64;
        samples.push(rosi_core::path::TrajectorySample {
            t,
            tcp: a + (b - a) * u,
            dir: -Vector3::z(),
            tool_on: i < n,
        });
        let v = if i % 2 == 0 { 0.5 * V } else { 1.5 * V };
        t += (b - a).norm() / n as f64 / v;
    }
    let dense = rosi_core::path::Trajectory {
        task: "T_ROB1".into(),
        samples,
    };
    let fc = simulate(&scene, &g.source(), &[&coarse], &opts).unwrap();
    let fd = simulate(&scene, &g.source(), &[&dense], &opts).unwrap();
    assert!(
        fd.substeps <= 2 * fc.substeps,
        "{} events for the dense trajectory, {} for the coarse",
        fd.substeps,
        fc.substeps
    );
    // Mean time per metre: (1/0.5 + 1/1.5)/2 / V = 4/3 / V.
    let scale = 4.0 / 3.0;
    let peak = fc.values.iter().copied().fold(0.0, f64::max);
    for (i, (c, d)) in fc.values.iter().zip(&fd.values).enumerate() {
        if scene.samples.points[i].x.abs() < 0.05 {
            assert!(
                (d - scale * c).abs() < 2e-3 * scale * peak,
                "sample {i}: {d} vs {}",
                scale * c
            );
        }
    }
}
