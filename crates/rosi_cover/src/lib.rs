//! RoSi3D coverage paths: raster strokes per patch at the tool stand-off, zig-zag linked,
//! patches ordered (TSP) and joined by clear transitions — one [`TaskPath`] per task.
//!
//! Entry points: [`cover`] (segmentation + tool parameters → [`TaskPath`]), [`ToolParams`]
//! (from a task's process parameters), [`CoverOptions`]; [`PathFigures`] (the original's table
//! 8.4: strokes, points, on-part and transition lengths); [`coverage`](mod@coverage) (every painted point
//! within the tool radius of a stroke?); [`slice`](mod@slice) (plane/mesh intersection);
//! [`TransitionPlanner`]; [`order`] (the patch-ordering TSP).
//!
//! Method (the original's chapter 5.2, with its weak spots fixed):
//! 1. Per patch, cutting planes perpendicular to the longer side `u` of the patch's oriented
//!    box (top = area-weighted mean normal), spaced `d_p = 2·r − d_o` *on the surface*: where
//!    the patch is steep along `u` the planes come closer ([`raster::plane_positions`]), so
//!    domes and cylinders are covered to their borders. Elongated patches whose planes cross
//!    them once either way (a disc's side band) get the planes perpendicular to the shorter
//!    side instead: strokes along the band ([`StrokeDirection`]), fewer stroke ends and links,
//!    unless a film estimate with the tool's footprint finds the strokes across clearly more
//!    even (a tapering, twisted blade).
//! 2. Plane/mesh intersections as polylines with surface normals, resampled at the point
//!    spacing, offset by the stand-off along the normal (spray direction = −normal).
//! 3. Stroke ends: extended by the overspray length past outer edges of the part (mesh
//!    boundaries and convex sharp edges; points with `on_part = false`) while the spray axis
//!    from the extended TCP misses the part (else the spray would coat another surface a second
//!    time, [`CoverOptions::extension_clear_range`]), stopped at borders
//!    shared with neighbouring patches (a symmetric footprint ending at a border plus the
//!    neighbour's starting there add up to an unbroken stroke, so no trim is needed) and at
//!    concave edges.
//! 4. Zig-zag links between consecutive strokes; long links go through the transition planner.
//! 5. Rasters of neighbouring patches whose strokes continue each other (a box's sides, the
//!    two halves of a band) are chained: each stroke runs over all of them in turn, with short
//!    tool-off hops, so that an even stroke count no longer leaves a patch where it was
//!    entered ([`CoverOptions::chain_gap`]).
//! 6. Parts narrower than the spray spot ([`small`]) are covered as their enclosing box
//!    (the planning pipeline decides, with [`CoverOptions::small_part_factor`]).
//! 7. Order by [`order::order`] (a TSP over the chains with four traversals each: sweep
//!    direction × start side, times the start piece of a closed ring; greedy nearest neighbour
//!    only if it fails); transitions by [`TransitionPlanner`].
//!
//! # Examples
//! ```
//! use rosi_core::Warnings;
//! use rosi_cover::{cover, coverage, CoverOptions, PathFigures, ToolParams};
//! use rosi_segment::{segment, SegmentOptions};
//! use rosi_shapes::{generate, ShapeKind, ShapeOptions};
//!
//! let cube = generate(ShapeKind::Cube, &ShapeOptions::default().with_target_triangles(1200));
//! let mut warnings = Warnings::new();
//! let seg = segment(&cube, &SegmentOptions::default(), &mut warnings);
//! let tool = ToolParams::new("T_ROB1", 0.05, 0.05, 0.15, 0.2);
//! let path = cover(&cube, &seg, &tool, &CoverOptions::default(), &mut warnings);
//! let fig = PathFigures::of(&path);
//! assert_eq!(fig.patches, 5);
//! assert!(coverage(&cube, &seg, &path, 0.01).is_complete());
//! ```

mod chain;
pub mod clearance;
pub mod coverage;
pub mod grid;
pub mod order;
pub mod raster;
pub mod slice;
pub mod small;
pub mod transition;

use rosi_cell::{TaskSettings, TransitionStrategy};
use rosi_core::math::{Point3, Vector3};
use rosi_core::mesh::{Topology, TriMesh};
use rosi_core::path::{PathPoint, PathSegment, SegmentKind, TaskPath};
use rosi_core::units::deg;
use rosi_core::Warnings;
use rosi_segment::Segmentation;
use serde::{Deserialize, Serialize};

use chain::{Chain, Piece};

pub use coverage::{coverage, CoverageReport};
pub use raster::PatchRaster;
pub use slice::{slice, CutLine, CutPoint};
pub use transition::{Transition, TransitionPlanner};

/// The stage name used for warnings.
pub const STAGE: &str = "cover";

/// The process parameters of one task that shape its path (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ToolParams {
    /// RAPID task name (`T_ROB1`).
    pub task: String,
    /// Tool effect radius r (m).
    pub tool_radius: f64,
    /// Overlap d_o of neighbouring strokes (m).
    pub overlap: f64,
    /// Stand-off of the TCP from the surface along the normal (m).
    pub standoff: f64,
    /// TCP speed along strokes (m/s).
    pub speed: f64,
    /// How to move between patches.
    pub transition: TransitionStrategy,
    /// Stroke spacing on the surface (m); `None`: the plain rule 2·r − d_o.
    #[serde(default)]
    pub stroke_spacing: Option<f64>,
    /// How far strokes run past outer edges (m) unless [`CoverOptions::overspray`] is set;
    /// `None`: the tool radius.
    #[serde(default)]
    pub end_extension: Option<f64>,
    /// The footprint the raster layouts of a patch are compared with
    /// ([`raster`](mod@raster) estimates each layout's film); `None`: the Gaussian of
    /// r = 2σ for the tool radius.
    #[serde(default)]
    pub footprint: Option<rosi_coat::Footprint>,
}

impl ToolParams {
    /// Parameters with the `auto` transition strategy.
    #[must_use]
    pub fn new(task: &str, tool_radius: f64, overlap: f64, standoff: f64, speed: f64) -> Self {
        Self {
            task: task.to_owned(),
            tool_radius,
            overlap,
            standoff,
            speed,
            transition: TransitionStrategy::Auto,
            stroke_spacing: None,
            end_extension: None,
            footprint: None,
        }
    }

    /// The parameters of a project task, with the end extension the coating model finds for
    /// its tool ([`rosi_coat::stroke_layout`]: for a spray task how far the gun's footprint
    /// must pass an edge for the edge to get 98 % of the film, for a dry task the tool
    /// radius). The spacing stays the plain rule: the model's optimised spacing (51.5 mm for
    /// the default gun instead of 50) lowers the demonstrator's CV by only 0.5 points and
    /// raises its transition share past issue 6's 5 %; set [`ToolParams::stroke_spacing`] to
    /// `rosi_coat::stroke_layout(t).spacing` to use it.
    #[must_use]
    pub fn from_task(t: &TaskSettings) -> Self {
        let layout = rosi_coat::stroke_layout(t);
        Self {
            task: t.task.clone(),
            tool_radius: t.tool_radius,
            overlap: t.overlap,
            standoff: t.standoff,
            speed: t.speed,
            transition: t.transition,
            stroke_spacing: None,
            end_extension: Some(layout.end_extension),
            footprint: Some(rosi_coat::source_for_task(t).footprint),
        }
    }

    /// The stroke spacing: [`ToolParams::stroke_spacing`] or d_p = 2·r − d_o (m), at least a
    /// tenth of the radius.
    #[must_use]
    pub fn spacing(&self) -> f64 {
        self.stroke_spacing
            .filter(|s| s.is_finite() && *s > 0.0)
            .unwrap_or(2.0 * self.tool_radius - self.overlap)
            .max(0.1 * self.tool_radius)
    }
}

/// Which way the strokes of a patch run relative to its oriented box (the patch frame's longer
/// side `u` and shorter side `v`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StrokeDirection {
    /// Cutting planes perpendicular to the longer side, strokes across it (the original's rule:
    /// many short strokes).
    AcrossLongSide,
    /// Cutting planes perpendicular to the shorter side, strokes along the longer side: fewer,
    /// longer strokes, so fewer stroke ends and turns (a narrow band such as the side of a
    /// disc gets strokes around it instead of many short ones across it). Where a plane would
    /// cross the patch more than once (the segmentation guarantees single crossings only
    /// across the long side), or where the patch's box is less elongated than
    /// [`CoverOptions::along_min_aspect`], the patch keeps [`StrokeDirection::AcrossLongSide`].
    AlongLongSide,
}

/// Options of [`cover`] (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CoverOptions {
    /// Distance of neighbouring points along a stroke (m). Default 10 mm.
    pub point_spacing: f64,
    /// How far strokes run past outer edges (m); `None`: the tool radius, so the whole
    /// footprint passes the edge and the edge gets the full coat. Default `None`.
    pub overspray: Option<f64>,
    /// Trim at borders shared with a neighbouring patch (m). Default 0 (see the crate docs).
    pub shared_trim: f64,
    /// Which way the strokes of a patch run. Default [`StrokeDirection::AlongLongSide`].
    pub stroke_direction: StrokeDirection,
    /// [`StrokeDirection::AlongLongSide`] applies to patches whose box's long side is at least
    /// this many times its short side. Default 2.
    pub along_min_aspect: f64,
    /// An overspray extension stops where the spray axis from its TCP would hit the part
    /// within this multiple of the stand-off (the spray would coat another surface of the part
    /// a second time, e.g. the dome beyond a disc's rim); 0 disables the check. Default 2.5
    /// (the jet's range of the coating model).
    pub extension_clear_range: f64,
    /// Edges whose faces' normals differ by more than this count as sharp (rad): convex ones
    /// are outer edges, concave ones stop strokes. Default 30°.
    pub sharp_angle: f64,
    /// Lower bound of the surface gradient of the sweep coordinate used to space the planes;
    /// bounds the plane density on faces almost perpendicular to the sweep. Default 0.1.
    pub min_gradient: f64,
    /// Overspray points whose surface point lies below this height along `up` are dropped
    /// (the table top); `None`: no limit. Default `None`.
    pub floor: Option<f64>,
    /// The up direction (table normal). Default +z.
    pub up: Vector3,
    /// Allowed shortfall of the transition clearance (fraction of the stand-off). Default 0.1.
    pub clearance_tolerance: f64,
    /// Links between strokes longer than this many stroke spacings go through the transition
    /// planner. Default 2.5.
    pub max_direct_link: f64,
    /// Rasters of patches whose strokes continue each other are run as one, each stroke over
    /// all of them in turn (a box's sides become rings), when every stroke end lies within
    /// this many stroke spacings of the next raster's matching stroke start; the hops between
    /// them are transitions. 0 runs every patch on its own. Default 0.5 (the hop is shorter
    /// than half a zig-zag link).
    pub chain_gap: f64,
    /// The spray direction along a stroke is the surface normal smoothed over this arc length
    /// (the standard deviation of a Gaussian window, m): the gun aims at the mean normal of the
    /// surface under its spot, so it rolls gradually over a bend much sharper than the spot (a
    /// rounded edge a few millimetres in radius) instead of swinging round with the normal,
    /// which its wrist could not follow at process speed and which piled paint on the edge; on
    /// evenly curved strokes the direction stays the normal (within 3σ of a stroke end it
    /// leans a little towards the stroke's inside). `None`: half the tool radius;
    /// `Some(0.0)`: the raw normals. Default `None`.
    pub aim_smoothing: Option<f64>,
    /// A part whose box across the table is at most this many spray-spot diameters (2·r of
    /// the spray task) on both sides is covered as its enclosing box ([`small`]); 0 never.
    /// Default 1.2. The planning pipeline applies it; [`cover`] covers the mesh it is given.
    pub small_part_factor: f64,
    /// Patch ordering (the TSP over the chained rasters, see [`route`]).
    pub order: order::OrderOptions,
    /// Nozzle clearance in concave corners: stroke points too close to the part get their
    /// spray direction tilted ([`clearance::keep_clearance`]).
    pub clearance: clearance::ClearanceOptions,
}

impl Default for CoverOptions {
    fn default() -> Self {
        Self {
            point_spacing: 0.010,
            overspray: None,
            shared_trim: 0.0,
            extension_clear_range: 2.5,
            stroke_direction: StrokeDirection::AlongLongSide,
            along_min_aspect: 2.0,
            sharp_angle: deg(30.0),
            min_gradient: 0.1,
            floor: None,
            up: Vector3::z(),
            clearance_tolerance: 0.1,
            max_direct_link: 2.5,
            chain_gap: 0.5,
            aim_smoothing: None,
            small_part_factor: 1.2,
            order: order::OrderOptions::default(),
            clearance: clearance::ClearanceOptions::default(),
        }
    }
}

impl CoverOptions {
    /// These options with `floor` set (m).
    #[must_use]
    pub fn with_floor(mut self, floor: Option<f64>) -> Self {
        self.floor = floor;
        self
    }
}

/// One way through a patch raster: sweep order reversed or not, first stroke reversed or not.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Variant {
    reverse_sweep: bool,
    flip: bool,
}

const VARIANTS: [Variant; 4] = [
    Variant {
        reverse_sweep: false,
        flip: false,
    },
    Variant {
        reverse_sweep: false,
        flip: true,
    },
    Variant {
        reverse_sweep: true,
        flip: false,
    },
    Variant {
        reverse_sweep: true,
        flip: true,
    },
];

/// The strokes of `chain` in the order and directions of `v`.
fn oriented(chain: &Chain, v: Variant) -> Vec<Vec<Piece>> {
    let mut strokes = chain.strokes.clone();
    if v.reverse_sweep {
        strokes.reverse();
    }
    for (i, s) in strokes.iter_mut().enumerate() {
        if (i % 2 == 1) != v.flip {
            chain::reverse_stroke(s);
        }
    }
    strokes
}

/// The first and last path point of `chain` run as `v`.
fn ends(chain: &Chain, v: Variant) -> Option<(PathPoint, PathPoint)> {
    let s = oriented(chain, v);
    let first = s.iter().flatten().find_map(|p| p.points.first())?;
    let last = s.iter().flatten().rev().find_map(|p| p.points.last())?;
    Some((*first, *last))
}

/// The coverage path of one task over the patches of `seg` (world-frame `mesh`, the one the
/// segmentation was made on): [`rasters`], [`keep_clear`], then [`route`].
#[must_use]
pub fn cover(
    mesh: &TriMesh,
    seg: &Segmentation,
    tool: &ToolParams,
    opts: &CoverOptions,
    warnings: &mut Warnings,
) -> TaskPath {
    let mut r = rasters(mesh, seg, tool, opts);
    let _ = keep_clear(mesh, &mut r, tool, opts, warnings);
    route(mesh, &r, tool, opts, warnings)
}

/// The gun clearance of `rasters` in concave corners ([`clearance::keep_clearance`] with the
/// tool's stand-off, the floor and [`CoverOptions::clearance`]); stroke points left out become
/// a `cavity-too-narrow` warning with their count and area.
pub fn keep_clear(
    mesh: &TriMesh,
    rasters: &mut Vec<PatchRaster>,
    tool: &ToolParams,
    opts: &CoverOptions,
    warnings: &mut Warnings,
) -> clearance::ClearanceFigures {
    let fig = clearance::keep_clearance(mesh, rasters, tool.standoff, opts.floor, &opts.clearance);
    if fig.dropped > 0 {
        warnings.push(
            STAGE,
            "cavity-too-narrow",
            format!(
                "{}: {} stroke points (about {:.0} cm²) left out: no spray direction within {:.0}° of the normal keeps the gun {:.0} mm from the part and the table",
                tool.task,
                fig.dropped,
                fig.dropped as f64 * opts.point_spacing * tool.spacing() * 1e4,
                opts.clearance.max_tilt.to_degrees(),
                opts.clearance.min_fraction * tool.standoff * 1e3,
            ),
        );
    }
    fig
}

/// The raster of every patch of `seg` for `tool` (patches without strokes are left out), in
/// patch order.
#[must_use]
pub fn rasters(
    mesh: &TriMesh,
    seg: &Segmentation,
    tool: &ToolParams,
    opts: &CoverOptions,
) -> Vec<PatchRaster> {
    let topo = Topology::build(mesh);
    let prox = (opts.extension_clear_range > 0.0)
        .then(|| grid::MeshProximity::new(mesh, raster::RAY_STEP_LIMIT));
    let ctx = raster::RasterContext {
        mesh,
        topo: &topo,
        seg,
        tool,
        opts,
        prox: prox.as_ref(),
    };
    seg.patches.iter().filter_map(|p| ctx.raster(p)).collect()
}

/// Chain the `rasters` where their strokes continue each other, order the chains (four
/// traversals each: sweep direction × start side, for a ring also per start piece), link
/// their strokes zig-zag and join the patches by transitions ([`TransitionPlanner`] with the tool's
/// strategy). Problems (transitions without the full clearance, failed ordering) become
/// warnings.
#[must_use]
pub fn route(
    mesh: &TriMesh,
    rasters: &[PatchRaster],
    tool: &ToolParams,
    opts: &CoverOptions,
    warnings: &mut Warnings,
) -> TaskPath {
    let mut path = TaskPath {
        task: tool.task.clone(),
        standoff: tool.standoff,
        speed: tool.speed,
        tool_radius: tool.tool_radius,
        segments: Vec::new(),
    };
    if rasters.is_empty() {
        return path;
    }
    // One ordering item per chain; a ring may start at any of its pieces.
    let forms: Vec<Vec<Chain>> = chain::chains(rasters, opts.chain_gap * tool.spacing())
        .into_iter()
        .map(|c| {
            let starts = if c.closed { c.members() } else { 1 };
            (0..starts).map(|k| c.rotated(k)).collect()
        })
        .collect();
    let end_points: Vec<Vec<Option<(PathPoint, PathPoint)>>> = forms
        .iter()
        .map(|f| {
            f.iter()
                .flat_map(|c| VARIANTS.iter().map(move |&v| ends(c, v)))
                .collect()
        })
        .collect();
    let ends_of: Vec<Vec<(Point3, Point3)>> = end_points
        .iter()
        .map(|alts| {
            alts.iter()
                .map(|e| {
                    e.map_or((Point3::origin(), Point3::origin()), |(a, b)| {
                        (a.tcp, b.tcp)
                    })
                })
                .collect()
        })
        .collect();
    let items: Vec<order::OrderItem> = ends_of
        .iter()
        .map(|alts| {
            order::OrderItem::new(
                alts.iter()
                    .map(|&(entry, exit)| order::Traversal { entry, exit })
                    .collect(),
            )
        })
        .collect();
    let planner = TransitionPlanner::new(mesh, tool.standoff, opts.clearance_tolerance, opts.up);
    // Few chains are ordered exactly, by the lengths of the transitions themselves: a hop
    // that the straight line would make through the part (from the side band over the rim
    // to the dome) costs its detour. Many are ordered by straight lines.
    let ordered = if items.len() <= opts.order.exact_max_items {
        let points = end_points
            .iter()
            .flatten()
            .flatten()
            .flat_map(|&(a, b)| [a, b]);
        let cost = transition::PlannedCost::new(&planner, tool.transition, points);
        order::order_with_cost(&items, None, &opts.order, &cost)
    } else {
        order::order(&items, None, &opts.order)
    };
    let visits: Vec<(usize, usize)> = match ordered {
        Ok(t) => t.visits.iter().map(|v| (v.item, v.alternative)).collect(),
        Err(e) => {
            warnings.push(
                STAGE,
                "order-failed",
                format!("{}: nearest-neighbour patch order used: {e}", tool.task),
            );
            nearest_neighbour(&ends_of)
        }
    };
    let mut unclear = 0usize;
    let mut prev_exit: Option<PathPoint> = None;
    for (item, alt) in visits {
        let Some(form) = forms[item].get(alt / VARIANTS.len()) else {
            continue;
        };
        let strokes = oriented(form, VARIANTS[alt % VARIANTS.len()]);
        for (i, stroke) in strokes.into_iter().enumerate() {
            for (k, piece) in stroke.into_iter().enumerate() {
                let (Some(first), Some(last)) =
                    (piece.points.first().copied(), piece.points.last().copied())
                else {
                    continue;
                };
                if let Some(prev) = prev_exit {
                    // Between strokes a zig-zag link; between patches (and between the pieces
                    // of a chained stroke) a transition.
                    let link = i > 0 && k == 0;
                    let direct =
                        (first.tcp - prev.tcp).norm() <= opts.max_direct_link * tool.spacing();
                    let points = if link && direct {
                        vec![
                            PathPoint {
                                on_part: false,
                                ..prev
                            },
                            PathPoint {
                                on_part: false,
                                ..first
                            },
                        ]
                    } else {
                        let t = planner.plan(&prev, &first, tool.transition);
                        if !t.clear {
                            unclear += 1;
                        }
                        t.points
                    };
                    path.segments.push(PathSegment {
                        kind: if link {
                            SegmentKind::Link
                        } else {
                            SegmentKind::Transition
                        },
                        patch: link.then_some(piece.patch),
                        tool_on: false,
                        points,
                        speed_scale: 1.0,
                    });
                }
                path.segments.push(PathSegment {
                    kind: SegmentKind::Stroke,
                    patch: Some(piece.patch),
                    tool_on: true,
                    points: piece.points,
                    speed_scale: 1.0,
                });
                prev_exit = Some(last);
            }
        }
    }
    if unclear > 0 {
        warnings.push(
            STAGE,
            "transition-not-clear",
            format!(
                "{}: {unclear} transition(s) come closer to the part than {:.0} % of the stand-off",
                tool.task,
                100.0 * (1.0 - opts.clearance_tolerance)
            ),
        );
    }
    path
}

/// The fallback visiting order over items with alternative (entry, exit) pairs: greedy nearest
/// neighbour from every start (up to 200 items; from item 0 above), the shortest travel kept
/// (ties: the first start).
fn nearest_neighbour(ends: &[Vec<(Point3, Point3)>]) -> Vec<(usize, usize)> {
    let mut best: Option<(f64, Vec<(usize, usize)>)> = None;
    let starts: Vec<(usize, usize)> = if ends.len() <= 200 {
        ends.iter()
            .enumerate()
            .flat_map(|(i, a)| (0..a.len()).map(move |k| (i, k)))
            .collect()
    } else {
        vec![(0, 0)]
    };
    for start in starts {
        let (len, tour) = greedy_from(ends, start);
        if best.as_ref().is_none_or(|(b, _)| len < *b) {
            best = Some((len, tour));
        }
    }
    best.map(|(_, t)| t).unwrap_or_default()
}

fn greedy_from(
    ends: &[Vec<(Point3, Point3)>],
    start: (usize, usize),
) -> (f64, Vec<(usize, usize)>) {
    let mut done = vec![false; ends.len()];
    let mut out = Vec::with_capacity(ends.len());
    done[start.0] = true;
    out.push(start);
    let mut at = ends[start.0][start.1].1;
    let mut total = 0.0;
    for _ in 1..ends.len() {
        let mut best: Option<(f64, usize, usize)> = None;
        for (i, alts) in ends.iter().enumerate() {
            if done[i] {
                continue;
            }
            for (a, (entry, _)) in alts.iter().enumerate() {
                let d = (entry - at).norm();
                if best.is_none_or(|(bd, ..)| d < bd) {
                    best = Some((d, i, a));
                }
            }
        }
        let Some((d, i, a)) = best else { break };
        done[i] = true;
        at = ends[i][a].1;
        total += d;
        out.push((i, a));
    }
    (total, out)
}

/// The figures of a task path (the original's table 8.4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathFigures {
    /// RAPID task name.
    pub task: String,
    /// Patches with strokes (0 for a small part covered as its enclosing box: its strokes
    /// belong to the box's sides, see [`small`]).
    pub patches: usize,
    /// Strokes.
    pub strokes: usize,
    /// Path points over all segments.
    pub points: usize,
    /// TCP length of the strokes (m), overspray extensions included.
    pub stroke_length: f64,
    /// TCP length of the strokes over the part (between points with `on_part`) (m).
    pub on_part_length: f64,
    /// TCP length of the zig-zag links (m).
    pub link_length: f64,
    /// TCP length of the transitions between patches (m).
    pub transition_length: f64,
    /// Total TCP length (m).
    pub total_length: f64,
    /// Transition length / total length (0 for an empty path).
    pub transition_share: f64,
}

impl PathFigures {
    /// The figures of `path`.
    #[must_use]
    pub fn of(path: &TaskPath) -> Self {
        let mut patches: Vec<_> = path.segments.iter().filter_map(|s| s.patch).collect();
        patches.sort_unstable();
        patches.dedup();
        let strokes = path
            .segments
            .iter()
            .filter(|s| s.kind == SegmentKind::Stroke)
            .count();
        let on_part_length = path
            .segments
            .iter()
            .filter(|s| s.kind == SegmentKind::Stroke)
            .flat_map(|s| s.points.windows(2))
            .filter(|w| w[0].on_part && w[1].on_part)
            .map(|w| (w[1].tcp - w[0].tcp).norm())
            .sum::<f64>()
            + 0.0; // an empty sum is −0.0
        let stroke_length = path.length_of(SegmentKind::Stroke);
        let link_length = path.length_of(SegmentKind::Link);
        let transition_length = path.length_of(SegmentKind::Transition);
        let total_length = path.length();
        Self {
            task: path.task.clone(),
            patches: patches.len(),
            strokes,
            points: path.point_count(),
            stroke_length,
            on_part_length,
            link_length,
            transition_length,
            total_length,
            transition_share: if total_length > 0.0 {
                transition_length / total_length
            } else {
                0.0
            },
        }
    }
}
