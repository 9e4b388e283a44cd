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
