//! Test and benchmark paths: raster strokes over the top of the built-in demonstrator
//! (disc Ø 400 × 35 mm with a dome Ø 240 × 100 mm) placed on the table of the default cell,
//! computed analytically (until the coverage stage hands over real paths).

use rosi_core::math::{Point3, Vector3};
use rosi_core::path::{PathPoint, PathSegment, SegmentKind, TaskPath};
use rosi_core::PatchId;

/// Geometry of the demonstrator top, world frame (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DemonstratorTop {
    /// Height of the flat top of the disc.
    pub disc_top: f64,
    /// Radius of the disc.
    pub disc_radius: f64,
    /// Base radius of the dome.
    pub dome_radius: f64,
    /// Height of the dome above the disc top.
    pub dome_height: f64,
}

impl Default for DemonstratorTop {
    /// On the default table (top at z = 0.80 m): disc top at 0.835 m.
    fn default() -> Self {
        Self {
            disc_top: 0.835,
            disc_radius: 0.200,
            dome_radius: 0.120,
            dome_height: 0.100,
        }
    }
}

impl DemonstratorTop {
    fn sphere(&self) -> (Point3, f64) {
        let (a, h) = (self.dome_radius, self.dome_height);
        let r = (a * a + h * h) / (2.0 * h);
        (Point3::new(0.0, 0.0, self.disc_top + h - r), r)
    }

    /// Surface point and outward normal above (x, y), `None` outside the disc.
    #[must_use]
    pub fn surface(&self, x: f64, y: f64) -> Option<(Point3, Vector3)> {
        let rr = x.hypot(y);
        if rr > self.disc_radius {
            return None;
        }
        if rr < self.dome_radius {
            let (c, r) = self.sphere();
            let z = c.z + (r * r - rr * rr).sqrt();
            let p = Point3::new(x, y, z);
            Some((p, (p - c) / r))
        } else {
            Some((Point3::new(x, y, self.disc_top), Vector3::z()))
        }
    }
}

fn point(top: &DemonstratorTop, x: f64, y: f64, standoff: f64) -> Option<(PathPoint, bool)> {
    let (s, n) = top.surface(x, y)?;
    let dome = x.hypot(y) < top.dome_radius;
    Some((
        PathPoint {
            tcp: s + n * standoff,
            dir: -n,
            surface: s,
            on_part: true,
        },
        dome,
    ))
}

/// Zig-zag raster strokes along x, `spacing` apart in y, sampled every `step`, over the top of
/// the demonstrator: strokes are split where they pass from the flat ring onto the dome, links
/// between strokes at stand-off with the tool off.
#[must_use]
pub fn raster_demonstrator(
    task: &str,
    standoff: f64,
    spacing: f64,
    step: f64,
    speed: f64,
) -> TaskPath {
    let top = DemonstratorTop::default();
    let mut segments: Vec<PathSegment> = Vec::new();
    let rows = (top.disc_radius / spacing).floor() as i64;
    let nx = (2.0 * top.disc_radius / step).ceil() as i64;
    for (k, row) in (-rows..=rows).enumerate() {
        let y = row as f64 * spacing;
        let mut xs: Vec<f64> = (0..=nx)
            .map(|i| -top.disc_radius + i as f64 * step)
            .collect();
        if k % 2 == 1 {
            xs.reverse();
        }
        // Pieces of constant surface kind (flat / dome).
        let mut pieces: Vec<(bool, Vec<PathPoint>)> = Vec::new();
        for &x in &xs {
            let Some((p, dome)) = point(&top, x, y, standoff) else {
                continue;
            };
            match pieces.last_mut() {
                Some((d, pts)) if *d == dome => pts.push(p),
                _ => pieces.push((dome, vec![p])),
            }
        }
        for (dome, pts) in pieces.into_iter().filter(|(_, p)| p.len() >= 2) {
            if let Some(prev) = segments.last() {
                let a = prev.points[prev.points.len() - 1];
                let b = pts[0];
                segments.push(PathSegment {
                    kind: SegmentKind::Link,
                    patch: None,
                    tool_on: false,
                    points: vec![a, b],
                    speed_scale: 1.0,
                });
            }
            segments.push(PathSegment {
                kind: SegmentKind::Stroke,
                patch: Some(PatchId::from_idx(usize::from(dome))),
                tool_on: true,
                points: pts,
                speed_scale: 1.0,
            });
        }
    }
    TaskPath {
        task: task.to_owned(),
        standoff,
        speed,
        tool_radius: spacing,
        segments,
    }
}
