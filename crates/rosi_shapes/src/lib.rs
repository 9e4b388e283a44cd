#![doc = include_str!("../README.md")]

mod builder;
pub mod dims;
mod revolve;
mod shapes;

use std::fmt;
use std::str::FromStr;

use rosi_core::mesh::TriMesh;
use serde::{Deserialize, Serialize};

/// The largest honoured [`ShapeOptions::target_triangles`]; larger targets are clamped to it.
pub const MAX_TARGET_TRIANGLES: usize = 20_000_000;

/// A built-in workpiece.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ShapeKind {
    /// A disc of 400 mm diameter and 35 mm thickness, its outer top edge rounded (R 5 mm), with
    /// a spherical dome (Ø 240 mm, 100 mm high) on top, like the original RoSi3D "UFO" cast
    /// part. Closed. CAD faces: 0 bottom, 1 rim, 2 rounded edge, 3 top of the disc, 4 dome.
    Demonstrator,
    /// A 200 mm cube. Closed. CAD faces: 0 −x, 1 +x, 2 −y, 3 +y, 4 bottom, 5 top.
    Cube,
    /// A torus lying flat, major radius 150 mm, minor radius 50 mm. Closed, one CAD face.
    Torus,
    /// A doubly curved open sheet like a car bonnet, 900 × 600 mm, 90 mm crown, front at +x.
    /// One boundary loop, normals up, one CAD face.
    Hood,
    /// A spherical dish, Ø 400 mm, 120 mm deep, 8 mm wall. Closed. CAD faces: 0 outside, 1 rim,
    /// 2 inside.
    Bowl,
    /// A turbine blade's convex side as an open sheet: 500 mm span along x, the chord
    /// narrowing from 220 mm at the root (−x) to 140 mm at the tip, a parabolic section with
    /// 12 % camber, twisted by 40° from root to tip. One boundary loop, normals up (the
    /// convex side), one CAD face.
    Blade,
    /// A 500 × 300 × 10 mm plate with five round through holes (4 × Ø 60, 1 × Ø 80 mm). Closed,
    /// genus 5. CAD faces: 0 top, 1 bottom, 2–5 the sides (−y, +x, +y, −x), 6–10 the holes.
    PlateHoles,
}

impl ShapeKind {
    /// Every built-in shape, in a fixed order.
    pub const ALL: [ShapeKind; 7] = [
        ShapeKind::Demonstrator,
        ShapeKind::Cube,
        ShapeKind::Torus,
        ShapeKind::Hood,
        ShapeKind::Bowl,
        ShapeKind::PlateHoles,
        ShapeKind::Blade,
    ];

    /// The name used on the command line and in project files (`"plate-holes"`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ShapeKind::Demonstrator => "demonstrator",
            ShapeKind::Cube => "cube",
            ShapeKind::Torus => "torus",
            ShapeKind::Hood => "hood",
            ShapeKind::Bowl => "bowl",
            ShapeKind::PlateHoles => "plate-holes",
            ShapeKind::Blade => "blade",
        }
    }

    /// A one-line description for `rosi3d shape --list`.
    #[must_use]
    pub fn description(self) -> &'static str {
        match self {
            ShapeKind::Demonstrator => {
                "disc Ø 400 × 35 mm, rounded top edge, dome Ø 240 × 100 mm on top (the RoSi3D \"UFO\"), closed"
            }
            ShapeKind::Cube => "cube 200 mm, closed",
            ShapeKind::Torus => "torus lying flat, major radius 150 mm, minor radius 50 mm, closed",
            ShapeKind::Hood => {
                "car bonnet: doubly curved open sheet 900 × 600 mm, 90 mm crown, front at +x"
            }
            ShapeKind::Bowl => "spherical dish Ø 400 mm, 120 mm deep, 8 mm wall, closed",
            ShapeKind::PlateHoles => {
                "plate 500 × 300 × 10 mm with 4 holes Ø 60 mm and 1 hole Ø 80 mm, closed, genus 5"
            }
            ShapeKind::Blade => {
                "turbine blade, convex side: open sheet, span 500 mm, chord 220 → 140 mm, 12 % camber, 40° twist"
            }
        }
    }

    /// Whether the surface is closed (encloses a volume); the hood and the blade are open
    /// sheets.
    #[must_use]
    pub fn is_closed(self) -> bool {
        !matches!(self, ShapeKind::Hood | ShapeKind::Blade)
    }
}

impl fmt::Display for ShapeKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown shape name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ShapeError {
    /// The name is none of [`ShapeKind::ALL`]'s names.
    #[error(
        "unknown shape {name:?}; known shapes: demonstrator, cube, torus, hood, bowl, plate-holes, blade"
    )]
    UnknownShape {
        /// The name given.
        name: String,
    },
}

impl FromStr for ShapeKind {
    type Err = ShapeError;

    /// Parse a name as printed by [`ShapeKind::name`] (ASCII case-insensitive; `_` may stand
    /// for `-`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let norm = s.trim().to_ascii_lowercase().replace('_', "-");
        ShapeKind::ALL
            .into_iter()
            .find(|k| k.name() == norm)
            .ok_or_else(|| ShapeError::UnknownShape { name: s.to_owned() })
    }
}

/// How finely to generate a shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShapeOptions {
    /// The wanted number of triangles (default 20 000). The result is within ±25 % of it from
    /// 500 to 2 000 000 triangles (in practice within 9 %); smaller targets give the coarsest
    /// mesh of the shape (12 to about 500 triangles), larger ones are clamped to
    /// [`MAX_TARGET_TRIANGLES`].
    pub target_triangles: usize,
}

impl Default for ShapeOptions {
    fn default() -> Self {
        Self {
            target_triangles: 20_000,
        }
    }
}

impl ShapeOptions {
    /// These options with `target_triangles` set.
    #[must_use]
    pub fn with_target_triangles(mut self, target_triangles: usize) -> Self {
        self.target_triangles = target_triangles;
        self
    }
}

/// Generate a built-in shape in metres, centred on the origin in x and y with its lowest point
/// at z = 0, welded (shared vertices), consistently oriented (outward, or up for the hood and the blade), with
/// one [`rosi_core::CadFaceId`] per smooth surface piece and the creases between them marked as
/// feature edges. Deterministic: the same options give the identical mesh.
///
/// # Examples
/// ```
/// use rosi_shapes::{generate, ShapeKind, ShapeOptions};
///
/// let mesh = generate(ShapeKind::Cube, &ShapeOptions::default().with_target_triangles(1200));
/// assert_eq!(mesh.face_count(), 1200);
/// assert!((mesh.signed_volume() - 0.2f64.powi(3)).abs() < 1e-12);
/// ```
#[must_use]
pub fn generate(kind: ShapeKind, opts: &ShapeOptions) -> TriMesh {
    let target = opts.target_triangles.clamp(1, MAX_TARGET_TRIANGLES);
    match kind {
        ShapeKind::Demonstrator => shapes::demonstrator(target),
        ShapeKind::Cube => shapes::cube(target),
        ShapeKind::Torus => shapes::torus(target),
        ShapeKind::Hood => shapes::hood(target),
        ShapeKind::Bowl => shapes::bowl(target),
        ShapeKind::PlateHoles => shapes::plate_holes(target),
        ShapeKind::Blade => shapes::blade(target),
    }
}
