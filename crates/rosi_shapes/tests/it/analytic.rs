//! Analytic areas and volumes of the shapes, from their nominal dimensions.

use std::f64::consts::PI;

use rosi_shapes::dims::*;
use rosi_shapes::ShapeKind;

fn cap_radius(a: f64, h: f64) -> f64 {
    (a * a + h * h) / (2.0 * h)
}

fn cap_volume(rho: f64, h: f64) -> f64 {
    PI * h * h * (3.0 * rho - h) / 3.0
}

fn hood_z(x: f64, y: f64) -> f64 {
    let s = (x / (HOOD_LENGTH / 2.0) + 1.0) / 2.0;
    let v = y / (HOOD_WIDTH / 2.0);
    HOOD_FALL * (1.0 - s * s) + HOOD_CROWN * (1.0 - v * v) * (1.0 - 0.5 * s)
}

/// The area of the hood by the midpoint rule on a 600 × 400 grid with analytic slopes.
fn hood_area() -> f64 {
    let (a, b) = (HOOD_LENGTH / 2.0, HOOD_WIDTH / 2.0);
    let (nx, ny) = (600, 400);
    let (dx, dy) = (HOOD_LENGTH / f64::from(nx), HOOD_WIDTH / f64::from(ny));
    let mut area = 0.0;
    for i in 0..nx {
        for j in 0..ny {
            let x = -a + dx * (f64::from(i) + 0.5);
            let y = -b + dy * (f64::from(j) + 0.5);
            let s = (x / a + 1.0) / 2.0;
            let v = y / b;
            // dz/dx = dz/ds · 1/(2a), dz/dy = dz/dv · 1/b
            let zs = -2.0 * HOOD_FALL * s - 0.5 * HOOD_CROWN * (1.0 - v * v);
            let zv = -2.0 * HOOD_CROWN * v * (1.0 - 0.5 * s);
            let (zx, zy) = (zs / (2.0 * a), zv / b);
            area += (1.0 + zx * zx + zy * zy).sqrt() * dx * dy;
        }
    }
    area
}

/// The blade's area and the volume between it and z = 0, by the midpoint rule on a 500 × 400
/// grid of (span, chord) with central-difference tangents of [`blade_point`].
fn blade_integrals() -> (f64, f64) {
    let (ns, nt) = (500, 400);
    let (ds, dt) = (1.0 / f64::from(ns), 1.0 / f64::from(nt));
    let e = 1e-6;
    let (mut area, mut volume) = (0.0, 0.0);
    for i in 0..ns {
        for j in 0..nt {
            let (s, t) = ((f64::from(i) + 0.5) * ds, (f64::from(j) + 0.5) * dt);
            let d = |a: [f64; 3], b: [f64; 3]| [0, 1, 2].map(|k| (b[k] - a[k]) / (2.0 * e));
            let ps = d(blade_point(s - e, t), blade_point(s + e, t));
            let pt = d(blade_point(s, t - e), blade_point(s, t + e));
            let n = [
                ps[1] * pt[2] - ps[2] * pt[1],
                ps[2] * pt[0] - ps[0] * pt[2],
                ps[0] * pt[1] - ps[1] * pt[0],
            ];
            let z = blade_point(s, t)[2] + blade_lift();
            area += (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() * ds * dt;
            volume += z * n[2] * ds * dt;
        }
    }
    (area, volume)
}

/// The blade's box from its boundary and a 200 × 200 grid of [`blade_point`], lifted.
fn blade_box() -> ([f64; 3], [f64; 3]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for i in 0..=200 {
        for j in 0..=200 {
            let mut p = blade_point(f64::from(i) / 200.0, f64::from(j) / 200.0);
            p[2] += blade_lift();
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    (lo, hi)
}

/// The analytic surface area (m²).
pub fn area(kind: ShapeKind) -> f64 {
    match kind {
        ShapeKind::Demonstrator => {
            let r = DEMONSTRATOR_DIAMETER / 2.0;
            let t = DEMONSTRATOR_DISC_THICKNESS;
            let f = DEMONSTRATOR_EDGE_RADIUS;
            let a = DEMONSTRATOR_DOME_DIAMETER / 2.0;
            let rho = cap_radius(a, DEMONSTRATOR_DOME_HEIGHT);
            // Pappus for the quarter-circle edge: arc length × path of its centroid.
            let fillet = 2.0 * PI * (r - f + 2.0 * f / PI) * (PI * f / 2.0);
            PI * r * r
                + 2.0 * PI * r * (t - f)
                + fillet
                + PI * ((r - f).powi(2) - a * a)
                + 2.0 * PI * rho * DEMONSTRATOR_DOME_HEIGHT
        }
        ShapeKind::Cube => 6.0 * CUBE_EDGE * CUBE_EDGE,
        ShapeKind::Torus => 4.0 * PI * PI * TORUS_MAJOR_RADIUS * TORUS_MINOR_RADIUS,
        ShapeKind::Hood => hood_area(),
        ShapeKind::Bowl => {
            let (r, h, w) = (BOWL_DIAMETER / 2.0, BOWL_DEPTH, BOWL_WALL);
            let rho = cap_radius(r, h);
            let ri2 = (rho - w).powi(2) - (rho - h).powi(2);
            2.0 * PI * rho * h + 2.0 * PI * (rho - w) * (h - w) + PI * (r * r - ri2)
        }
        ShapeKind::PlateHoles => {
            let holes: f64 = PLATE_HOLES.iter().map(|h| PI * h.2 * h.2 / 4.0).sum();
            let walls: f64 = PLATE_HOLES.iter().map(|h| PI * h.2 * PLATE_THICKNESS).sum();
            2.0 * (PLATE_LENGTH * PLATE_WIDTH - holes)
                + 2.0 * (PLATE_LENGTH + PLATE_WIDTH) * PLATE_THICKNESS
                + walls
        }
        ShapeKind::Blade => blade_integrals().0,
        _ => unreachable!("a new shape needs its analytic area"),
    }
}

/// The analytic enclosed volume (m³); for the hood and the blade, the volume between the
/// sheet and z = 0.
pub fn volume(kind: ShapeKind) -> f64 {
    match kind {
        ShapeKind::Demonstrator => {
            let r = DEMONSTRATOR_DIAMETER / 2.0;
            let f = DEMONSTRATOR_EDGE_RADIUS;
            let a = DEMONSTRATOR_DOME_DIAMETER / 2.0;
            let rho = cap_radius(a, DEMONSTRATOR_DOME_HEIGHT);
            // The rounding removes (square corner − quarter disc) revolved (first moments).
            let moment = f * f * (r - f / 2.0) - PI * f * f / 4.0 * (r - f + 4.0 * f / (3.0 * PI));
            PI * r * r * DEMONSTRATOR_DISC_THICKNESS - 2.0 * PI * moment
                + cap_volume(rho, DEMONSTRATOR_DOME_HEIGHT)
        }
        ShapeKind::Cube => CUBE_EDGE.powi(3),
        ShapeKind::Torus => 2.0 * PI * PI * TORUS_MAJOR_RADIUS * TORUS_MINOR_RADIUS.powi(2),
        ShapeKind::Hood => HOOD_LENGTH * HOOD_WIDTH * (2.0 * HOOD_FALL / 3.0 + HOOD_CROWN / 2.0),
        ShapeKind::Bowl => {
            let (r, h, w) = (BOWL_DIAMETER / 2.0, BOWL_DEPTH, BOWL_WALL);
            let rho = cap_radius(r, h);
            cap_volume(rho, h) - cap_volume(rho - w, h - w)
        }
        ShapeKind::PlateHoles => {
            let holes: f64 = PLATE_HOLES.iter().map(|h| PI * h.2 * h.2 / 4.0).sum();
            (PLATE_LENGTH * PLATE_WIDTH - holes) * PLATE_THICKNESS
        }
        ShapeKind::Blade => blade_integrals().1,
        _ => unreachable!("a new shape needs its analytic volume"),
    }
}

/// The nominal bounding box `(min, max)`.
pub fn bbox(kind: ShapeKind) -> ([f64; 3], [f64; 3]) {
    let sym = |x: f64, y: f64, z: f64| ([-x / 2.0, -y / 2.0, 0.0], [x / 2.0, y / 2.0, z]);
    match kind {
        ShapeKind::Demonstrator => sym(
            DEMONSTRATOR_DIAMETER,
            DEMONSTRATOR_DIAMETER,
            DEMONSTRATOR_DISC_THICKNESS + DEMONSTRATOR_DOME_HEIGHT,
        ),
        ShapeKind::Cube => sym(CUBE_EDGE, CUBE_EDGE, CUBE_EDGE),
        ShapeKind::Torus => {
            let d = 2.0 * (TORUS_MAJOR_RADIUS + TORUS_MINOR_RADIUS);
            sym(d, d, 2.0 * TORUS_MINOR_RADIUS)
        }
        ShapeKind::Hood => sym(HOOD_LENGTH, HOOD_WIDTH, hood_z(-HOOD_LENGTH / 2.0, 0.0)),
        ShapeKind::Bowl => sym(BOWL_DIAMETER, BOWL_DIAMETER, BOWL_DEPTH),
        ShapeKind::PlateHoles => sym(PLATE_LENGTH, PLATE_WIDTH, PLATE_THICKNESS),
        ShapeKind::Blade => blade_box(),
        _ => unreachable!("a new shape needs its box"),
    }
}

#[test]
fn the_hood_crown_is_as_documented() {
    let crown = bbox(ShapeKind::Hood).1[2];
    assert!((crown - 0.090).abs() < 1e-12, "{crown}");
    // lowest point at the front corners
    assert!(hood_z(HOOD_LENGTH / 2.0, HOOD_WIDTH / 2.0).abs() < 1e-12);
}

#[test]
fn the_blade_rests_on_its_root_corner() {
    let (lo, hi) = bbox(ShapeKind::Blade);
    assert!(lo[2].abs() < 1e-12, "{lo:?}");
    assert!((hi[0] - lo[0] - BLADE_SPAN).abs() < 1e-12);
    // The root section's chord ends (the widest section, turned by 20°) set the width.
    let width = BLADE_ROOT_CHORD * (0.5 * BLADE_TWIST).cos();
    assert!((hi[1] - lo[1] - width).abs() < 1e-9, "{lo:?} {hi:?}");
}
