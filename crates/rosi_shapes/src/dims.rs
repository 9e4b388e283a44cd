//! The nominal dimensions of the built-in shapes, in metres.
//!
//! Every shape is centred on the origin in x and y, with its lowest point at z = 0.

/// Demonstrator: diameter of the disc.
pub const DEMONSTRATOR_DIAMETER: f64 = 0.400;
/// Demonstrator: thickness of the disc (height of the cylindrical rim).
pub const DEMONSTRATOR_DISC_THICKNESS: f64 = 0.035;
/// Demonstrator: radius of the rounded outer top edge of the disc (the bottom edge is sharp).
pub const DEMONSTRATOR_EDGE_RADIUS: f64 = 0.005;
/// Demonstrator: base diameter of the dome (a spherical cap on top of the disc).
pub const DEMONSTRATOR_DOME_DIAMETER: f64 = 0.240;
/// Demonstrator: height of the dome above the top of the disc.
pub const DEMONSTRATOR_DOME_HEIGHT: f64 = 0.100;

/// Cube: edge length.
pub const CUBE_EDGE: f64 = 0.200;

/// Torus: major radius (axis to tube centre), lying flat (axis = z).
pub const TORUS_MAJOR_RADIUS: f64 = 0.150;
/// Torus: minor radius (tube radius).
pub const TORUS_MINOR_RADIUS: f64 = 0.050;

/// Hood: length of the footprint (x, front at +x).
pub const HOOD_LENGTH: f64 = 0.900;
/// Hood: width of the footprint (y).
pub const HOOD_WIDTH: f64 = 0.600;
/// Hood: fall from the back edge to the front edge along the centre line (the longitudinal
/// part of the crown).
pub const HOOD_FALL: f64 = 0.050;
/// Hood: crown across the width at the back edge (halved towards the front edge).
pub const HOOD_CROWN: f64 = 0.040;

/// Blade: span (x, root at −x).
pub const BLADE_SPAN: f64 = 0.500;
/// Blade: chord at the root (the chord narrows linearly to the tip).
pub const BLADE_ROOT_CHORD: f64 = 0.220;
/// Blade: chord at the tip.
pub const BLADE_TIP_CHORD: f64 = 0.140;
/// Blade: camber, the height of the section's parabolic arc over its chord.
pub const BLADE_CAMBER: f64 = 0.12;
/// Blade: twist from root to tip about the span axis (rad): the sections turn from
/// −20° to +20° about x.
pub const BLADE_TWIST: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// The blade's surface point at span parameter `s` and chord parameter `t` (both in [0, 1]),
/// before it is lifted to rest at z = 0: a parabolic arc of height [`BLADE_CAMBER`] × chord
/// over the chord, turned by the twist at `s`.
#[must_use]
pub fn blade_point(s: f64, t: f64) -> [f64; 3] {
    let c = BLADE_ROOT_CHORD + (BLADE_TIP_CHORD - BLADE_ROOT_CHORD) * s;
    let y = (t - 0.5) * c;
    let z = BLADE_CAMBER * c * 4.0 * t * (1.0 - t);
    let (sin, cos) = (BLADE_TWIST * (s - 0.5)).sin_cos();
    [BLADE_SPAN * (s - 0.5), y * cos - z * sin, y * sin + z * cos]
}

/// The lift that puts the blade's lowest point (the trailing corner of the root section) at
/// z = 0.
#[must_use]
pub fn blade_lift() -> f64 {
    0.5 * BLADE_ROOT_CHORD * (0.5 * BLADE_TWIST).sin()
}

/// Bowl: outer rim diameter.
pub const BOWL_DIAMETER: f64 = 0.400;
/// Bowl: outer depth (height of the rim above the lowest point).
pub const BOWL_DEPTH: f64 = 0.120;
/// Bowl: wall thickness (inner and outer surfaces are concentric spherical caps).
pub const BOWL_WALL: f64 = 0.008;

/// Plate with holes: length (x).
pub const PLATE_LENGTH: f64 = 0.500;
/// Plate with holes: width (y).
pub const PLATE_WIDTH: f64 = 0.300;
/// Plate with holes: thickness (z).
pub const PLATE_THICKNESS: f64 = 0.010;
/// Plate with holes: the through holes as (centre x, centre y, diameter), plate centred on the
/// origin.
pub const PLATE_HOLES: [(f64, f64, f64); 5] = [
    (-0.200, -0.100, 0.060),
    (0.200, -0.100, 0.060),
    (-0.200, 0.100, 0.060),
    (0.200, 0.100, 0.060),
    (0.0, 0.0, 0.080),
];

/// Outer radius of the sphere of a cap with base radius `a` and height `h`.
#[must_use]
pub(crate) fn cap_sphere_radius(a: f64, h: f64) -> f64 {
    (a * a + h * h) / (2.0 * h)
}
