//! Tool paths and timed tool trajectories: the hand-over types between the stages.
//!
//! - [`TaskPath`] is what coverage planning (`rosi_cover`) produces and motion planning
//!   (`rosi_motion`) consumes: an ordered list of [`PathSegment`]s per task (sprayer or dryer),
//!   each a polyline of [`PathPoint`]s in the **world frame**, metres.
//! - [`Trajectory`] is what motion planning produces (after point reduction, configuration choice
//!   and timing) and coating simulation (`rosi_coat`) consumes: TCP samples over time.
//!
//! Conventions (see ARCHITECTURE.md §3): the tool z axis is the spray direction, pointing from the
//! gun towards the surface; a path point's `tcp` is where the tool centre point must be (at the
//! stand-off from the surface along the outward normal), `dir` is the unit spray direction (for a
//! path point normally the inverted surface normal).

use serde::{Deserialize, Serialize};

use crate::ids::PatchId;
use crate::math::{Point3, Vector3};

/// What a path segment is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// A raster stroke over a patch (tool on).
    Stroke,
    /// The turn between two neighbouring strokes of one patch (zig-zag link).
    Link,
    /// Travel between two patches, clear of the part (tool off).
    Transition,
    /// From the home/approach pose to the first stroke, or back (tool off).
    Approach,
}

/// One point of a tool path, world frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathPoint {
    /// Where the tool centre point must be.
    pub tcp: Point3,
    /// Unit spray direction (tool z), from the gun towards the surface.
    pub dir: Vector3,
    /// The surface point the spray axis aims at (`tcp + standoff·dir` on a path at stand-off);
    /// for points off the part (overspray extension, transitions) the point on the extended
    /// cutting line.
    pub surface: Point3,
    /// Whether the point lies over the part (`false` for overspray extensions beyond an outer
    /// edge and for transition points).
    pub on_part: bool,
}

/// A polyline of path points with one purpose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathSegment {
    /// What the segment is for.
    pub kind: SegmentKind,
    /// The patch a stroke or link belongs to (`None` for transitions and approaches).
    pub patch: Option<PatchId>,
    /// Whether the tool (spray gun or hot-air gun) is on along this segment.
    pub tool_on: bool,
    /// The points in travel order (at least two).
    pub points: Vec<PathPoint>,
    /// Factor on the programmed TCP speed along this segment (1 = the task's speed; below 1
    /// slower, i.e. more film): set by film levelling, which evens out the film between strokes
    /// from the coating model. Written to path files only when it is not 1.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub speed_scale: f64,
}

fn one() -> f64 {
    1.0
}

#[expect(
    clippy::trivially_copy_pass_by_ref,
    reason = "the signature serde's skip_serializing_if calls"
)]
fn is_one(v: &f64) -> bool {
    *v == 1.0
}

impl PathSegment {
    /// Polyline length of the TCP path, metres.
    #[must_use]
    pub fn length(&self) -> f64 {
        positive_zero(
            self.points
                .windows(2)
                .map(|w| (w[1].tcp - w[0].tcp).norm())
                .sum(),
        )
    }
}

/// `x` with an empty sum's −0.0 made +0.0 (reports printed "−0.00 m" for no transitions).
fn positive_zero(x: f64) -> f64 {
    x + 0.0
}

/// The ordered tool path of one task (one robot, one process).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TaskPath {
    /// RAPID task name of the robot that runs it (`T_ROB1`, `T_ROB2`).
    pub task: String,
    /// Tool stand-off used to offset the path from the surface, metres.
    pub standoff: f64,
    /// Programmed TCP speed along strokes, m/s.
    pub speed: f64,
    /// Tool effect radius, metres.
    pub tool_radius: f64,
    /// The segments in execution order.
    pub segments: Vec<PathSegment>,
}

impl TaskPath {
    /// Total TCP path length of all segments, metres.
    #[must_use]
    pub fn length(&self) -> f64 {
        positive_zero(self.segments.iter().map(PathSegment::length).sum())
    }

    /// Total TCP path length of the segments of `kind`, metres.
    #[must_use]
    pub fn length_of(&self, kind: SegmentKind) -> f64 {
        positive_zero(
            self.segments
                .iter()
                .filter(|s| s.kind == kind)
                .map(PathSegment::length)
                .sum(),
        )
    }

    /// Number of path points over all segments.
    #[must_use]
    pub fn point_count(&self) -> usize {
        self.segments.iter().map(|s| s.points.len()).sum()
    }
}

/// One sample of a timed tool trajectory, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    /// Time since the start of the task's program, seconds.
    pub t: f64,
    /// TCP position.
    pub tcp: Point3,
    /// Unit tool z axis (spray direction).
    pub dir: Vector3,
    /// Whether the tool is on from this sample to the next.
    pub tool_on: bool,
}

/// A timed TCP trajectory of one task, sampled densely enough for deposition simulation
/// (piecewise linear between samples).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Trajectory {
    /// RAPID task name.
    pub task: String,
    /// Samples in time order (non-decreasing `t`).
    pub samples: Vec<TrajectorySample>,
}

impl Trajectory {
    /// Duration from the first to the last sample, seconds.
    #[must_use]
    pub fn duration(&self) -> f64 {
        match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => b.t - a.t,
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: f64) -> PathPoint {
        PathPoint {
            tcp: Point3::new(x, 0.0, 0.15),
            dir: -Vector3::z(),
            surface: Point3::new(x, 0.0, 0.0),
            on_part: true,
        }
    }

    #[test]
    fn lengths_sum_per_kind() {
        let seg = |kind, xs: &[f64]| PathSegment {
            kind,
            patch: None,
            tool_on: kind == SegmentKind::Stroke,
            points: xs.iter().map(|&x| pt(x)).collect(),
            speed_scale: 1.0,
        };
        let p = TaskPath {
            task: "T_ROB1".into(),
            standoff: 0.15,
            speed: 0.2,
            tool_radius: 0.05,
            segments: vec![
                seg(SegmentKind::Stroke, &[0.0, 0.5, 1.0]),
                seg(SegmentKind::Transition, &[1.0, 1.25]),
                seg(SegmentKind::Stroke, &[1.25, 2.0]),
            ],
        };
        assert!((p.length_of(SegmentKind::Stroke) - 1.75).abs() < 1e-12);
        assert!((p.length_of(SegmentKind::Transition) - 0.25).abs() < 1e-12);
        assert_eq!(p.point_count(), 7);
    }

    #[test]
    fn trajectory_duration() {
        let s = |t| TrajectorySample {
            t,
            tcp: Point3::origin(),
            dir: -Vector3::z(),
            tool_on: true,
        };
        assert_eq!(Trajectory::default().duration(), 0.0);
        let tr = Trajectory {
            task: "T_ROB1".into(),
            samples: vec![s(1.0), s(3.5)],
        };
        assert!((tr.duration() - 2.5).abs() < 1e-12);
    }
}
