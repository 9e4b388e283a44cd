//! Configuration choice over a whole program: a ladder graph with one rung per target and one
//! node per IK solution × free rotation about tool z, solved by dynamic programming.
//!
//! Edge cost = `max_i |Δq_i| / v_i + 0.1 · Σ_i |Δq_i| / v_i` (the time of the move at full axis
//! speeds plus a small tie breaker). A linear or circular edge is infeasible when it changes
//! the arm configuration (`cfx`), when any axis would change by more than
//! [`MotionOptions::max_linear_joint_step`], or when its verification (interpolation) found a
//! jump or a collision. Ties are broken by the lowest node index, so results are deterministic.

use std::collections::HashMap;

use rayon::prelude::*;
use rosi_core::math::{Point3, Pose, Translation3, UnitQuaternion, Vector3};
use rosi_robot::{ConfData, IkError, IkSolutions, Joints, RobotModel};

use crate::targets::{circle_through, rotate_about_z};
use crate::{CollisionCheck, MotionOptions, UnreachableKind};

/// How a rung is reached from the one before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeKind {
    /// Joint interpolation (`MoveJ`, `MoveAbsJ`).
    Joint,
    /// Straight TCP motion.
    Linear,
    /// First half of a circular move: to its circle point.
    ArcVia,
    /// Second half of a circular move: from the circle point to its end.
    ArcEnd,
}

/// One rung of the ladder: a target frame (free rotation 0) or a fixed joint pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rung {
    /// The TCP frame in the world with free rotation 0.
    pub frame: Pose,
    /// A fixed joint pose (home) instead of IK nodes.
    pub fixed: Option<Joints>,
    /// How the rung is reached.
    pub edge: EdgeKind,
    /// A linear edge into this rung may become a joint move (tool off) when no configuration
    /// can follow the line.
    pub joint_fallback: bool,
}

/// The robot a search runs for.
#[derive(Clone, Copy, Debug)]
pub struct RobotContext<'a> {
    /// Kinematic model.
    pub model: &'a RobotModel,
    /// Base frame in the world.
    pub base: &'a Pose,
    /// TCP in the flange frame.
    pub tool: &'a Pose,
    /// Index into `Project::robots` (passed to the collision check).
    pub index: usize,
    /// Distance along tool z from the TCP to the aim point on the surface (m, the stand-off):
    /// tilted targets turn about that point so the spray still lands where planned.
    pub pivot: f64,
}

impl RobotContext<'_> {
    /// TCP frame in the world for `j`.
    #[must_use]
    pub fn tcp(&self, j: &Joints) -> Pose {
        self.model.forward_world(self.base, j, self.tool)
    }

    fn ik(&self, tcp: &Pose, opts: &MotionOptions, out: &mut IkSolutions) -> Result<(), IkError> {
        let tool0 = self.base.inverse() * tcp * self.tool.inverse();
        self.model.inverse_into(&tool0, &opts.ik, out)
    }
}

/// A node: one joint solution of a rung.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// ABB joints.
    pub joints: Joints,
    /// Confdata.
    pub conf: ConfData,
    /// The free rotation about tool z (rad).
    pub angle: f64,
    /// The TCP frame of this node in the world (the rung's frame turned by `angle`, and
    /// tilted about the aim point where the untilted frame had no free configuration).
    pub pose: Pose,
    /// The tilt of the spray direction from the rung's frame (rad; 0 when untilted).
    pub tilt: f64,
    /// How far the TCP is backed off along tool z beyond the stand-off (m; 0 at the planned
    /// stand-off, see [`MotionOptions::backoff_step`]).
    pub backoff: f64,
}

/// Result of interpolating one chosen edge.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeCheck {
    /// Joint samples from the start node to the end node (both included).
    pub samples: Vec<Joints>,
    /// TCP frames of the samples (world).
    pub poses: Vec<Pose>,
    /// The joints jump (configuration change, branch lost, or a different end).
    pub jump: bool,
    /// Some sample collides.
    pub collision: bool,
    /// What the first colliding sample hits, where the collision check can say.
    pub what: Option<String>,
    /// A linear edge that had to become a joint move ([`Rung::joint_fallback`]).
    pub as_joint: bool,
}

/// The outcome of [`solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Per rung: the chosen node, `None` when the rung is unreachable.
    pub chosen: Vec<Option<Node>>,
    /// Per unreachable rung: why, as a kind and in words.
    pub reasons: Vec<Option<(UnreachableKind, String)>>,
    /// Per rung with a chosen node except the first: the check of the edge into it from the
    /// previous reachable rung.
    pub edges: Vec<Option<EdgeCheck>>,
}

/// The free rotations tried per target: 0, ±step, ±2·step, … within ±max (no duplicate of
/// ±180°).
#[must_use]
pub fn free_angles(opts: &MotionOptions) -> Vec<f64> {
    let step = opts.free_angle_step.max(1e-3);
    let k = (opts.free_angle_max / step + 1e-9).floor() as i64;
    let mut out = vec![0.0];
    for i in 1..=k {
        let a = step * i as f64;
        out.push(a);
        if (2.0 * a - std::f64::consts::TAU).abs() > 1e-9 {
            out.push(-a);
        }
    }
    out
}

/// Per rung: its free nodes, or why it has none.
type RungNodes = (Vec<Node>, Option<(UnreachableKind, String)>);

fn reason_of(e: &IkError) -> String {
    e.to_string()
}

/// The nodes of every rung (IK × free rotations, collision-free ones), or why there are none.
fn build_nodes(
    ctx: &RobotContext<'_>,
    rungs: &[Rung],
    coll: &dyn CollisionCheck,
    opts: &MotionOptions,
    widen: &[u8],
) -> Vec<RungNodes> {
    let angles = free_angles(opts);
    let all_tilts = tilts_up_to(opts, opts.max_tilt.max(opts.max_tilt_split));
    let base_levels = tilt_levels(opts, opts.max_tilt);
    let split_levels = tilt_levels(opts, opts.max_tilt_split);
    rungs
        .par_iter()
        .enumerate()
        .map(|(ri, rung)| {
            let widened = usize::from(widen.get(ri).copied().unwrap_or(0));
            if let Some(j) = rung.fixed {
                let ok = coll.pose_free(ctx.index, &j);
                let node = Node {
                    joints: j,
                    conf: ctx.model.confdata(&j),
                    angle: 0.0,
                    pose: ctx.tcp(&j),
                    tilt: 0.0,
                    backoff: 0.0,
                };
                return if ok {
                    (vec![node], None)
                } else {
                    let what = coll.collision_of(ctx.index, &j);
                    let reason = what.map_or_else(
                        || "the fixed pose collides".to_owned(),
                        |w| format!("the fixed pose collides: {w}"),
                    );
                    (Vec::new(), Some((UnreachableKind::Collision, reason)))
                };
            }
            let mut nodes = Vec::new();
            let mut sols = IkSolutions::new();
            let mut first_err = None;
            // Colliding configurations, described only when the rung ends up without a node.
            let mut colliding: Vec<Joints> = Vec::new();
            // The frame as planned first; tilted ones only where it has no free node.
            let levels = if widened > base_levels {
                widened.min(split_levels.max(base_levels))
            } else {
                base_levels
            };
            // Split-move targets also get the gun backed off along its axis (the aim point
            // kept), tilted as before.
            let backoffs = if widened > base_levels && ctx.pivot > 0.0 {
                backoff_levels(opts)
            } else {
                0
            };
            for k in 0..=backoffs {
                let back = ctx.pivot * opts.backoff_step * k as f64;
                let start = rung.frame * Translation3::new(0.0, 0.0, -back);
                let pivot = ctx.pivot + back;
                let frames = std::iter::once((start, 0.0)).chain(
                    all_tilts
                        .iter()
                        .map(|&(az, t)| (tilted(&start, pivot, az, t), t)),
                );
                for (fi, (base, tilt)) in frames.enumerate() {
                    // A tilt only when the smaller ones (every direction) found nothing.
                    // (A widened rung also gets its first `widen[r]` tilt levels next to its
                    // own nodes.)
                    let az = opts.tilt_azimuths.max(1);
                    let level = if fi == 0 { 0 } else { (fi - 1) / az + 1 };
                    if level > levels
                        || (fi > 0 && (fi - 1) % az == 0 && !nodes.is_empty() && level > widened)
                    {
                        break;
                    }
                    for &a in &angles {
                        let f = rotate_about_z(&base, a);
                        match ctx.ik(&f, opts, &mut sols) {
                            Ok(()) => {
                                for s in &sols {
                                    if coll.pose_free(ctx.index, &s.joints) {
                                        nodes.push(Node {
                                            joints: s.joints,
                                            conf: s.conf,
                                            angle: a,
                                            pose: f,
                                            tilt,
                                            backoff: back,
                                        });
                                    } else {
                                        colliding.push(s.joints);
                                    }
                                }
                            }
                            Err(e) => {
                                if first_err.is_none() {
                                    first_err = Some(e);
                                }
                            }
                        }
                    }
                }
            }
            let reason = if nodes.is_empty() {
                Some(if !colliding.is_empty() {
                    let kind = UnreachableKind::Collision;
                    let mut hits: std::collections::BTreeMap<String, usize> = Default::default();
                    for j in &colliding {
                        if let Some(what) = coll.collision_of(ctx.index, j) {
                            *hits.entry(what).or_default() += 1;
                        }
                    }
                    let colliding = colliding.len();
                    // The most frequent collision first (ties by text, deterministic).
                    let mut h: Vec<_> = hits.into_iter().collect();
                    h.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
                    let what: Vec<String> = h
                        .iter()
                        .take(2)
                        .map(|(w, n)| format!("{w} ({n})"))
                        .collect();
                    if what.is_empty() {
                        (
                            kind,
                            format!("every one of {colliding} configurations collides"),
                        )
                    } else {
                        (
                            kind,
                            format!(
                                "every one of {colliding} configurations collides: {}",
                                what.join(", ")
                            ),
                        )
                    }
                } else {
                    first_err.map_or_else(
                        || (UnreachableKind::Other, "no IK solution".to_owned()),
                        |e| (UnreachableKind::of_ik(&e), reason_of(&e)),
                    )
                })
            } else {
                None
            };
            (nodes, reason)
        })
        .collect()
}

fn edge_cost(inv_speed: &[f64; 6], a: &Joints, b: &Joints) -> f64 {
    let mut mx = 0.0f64;
    let mut sum = 0.0;
    for ((x, y), w) in a.0.iter().zip(&b.0).zip(inv_speed) {
        let t = (y - x).abs() * w;
        mx = mx.max(t);
        sum += t;
    }
    mx + 0.1 * sum
}

fn linear_feasible(a: &Node, b: &Node, opts: &MotionOptions) -> bool {
    a.conf.cfx == b.conf.cfx && a.joints.max_abs_diff(&b.joints) <= opts.max_linear_joint_step
}

/// The tilt (rad) a back-off by the whole stand-off costs as much as in the search: a 20 %
/// back-off as an 11° tilt. (Dearer back-offs, e.g. 3 rad, make the search try more tilted
/// edges first, which the ban rounds then cannot all clear: the cube's far-face bottom stroke
/// stays colliding.)
const BACKOFF_AS_TILT: f64 = 1.0;

/// Penalty added to an edge that is infeasible but the only way on (reported as a jump).
const JUMP_PENALTY: f64 = 1.0e4;

/// Penalty (s) of turning a linear tool-off move into a joint move.
const FALLBACK_PENALTY: f64 = 1.0;

type Banned = HashMap<(usize, u32, u32), ()>;

/// Dynamic programming over the reachable rungs: the cheapest cost into every node and its
/// predecessor, kept so that a search with more banned edges recomputes only from the first
/// rung with a new ban on.
struct Dp {
    /// The reachable rungs.
    live: Vec<usize>,
    /// Per reachable rung (index into `live`): the cheapest cost into each node.
    cost: Vec<Vec<f64>>,
    /// Per reachable rung: the predecessor of each node on its cheapest way.
    back: Vec<Vec<u32>>,
}

impl Dp {
    fn new(nodes: &[RungNodes]) -> Self {
        let live: Vec<usize> = (0..nodes.len())
            .filter(|&r| !nodes[r].0.is_empty())
            .collect();
        Self {
            live,
            cost: Vec::new(),
            back: Vec::new(),
        }
    }

    /// Recompute from rung `from` on (the rungs before keep their costs) and return the
    /// chosen node index per rung.
    #[allow(clippy::too_many_arguments, reason = "internal helper of the search")]
    fn run(
        &mut self,
        from: usize,
        nodes: &[RungNodes],
        rungs: &[Rung],
        inv_speed: &[f64; 6],
        banned: &Banned,
        opts: &MotionOptions,
        pivot: f64,
    ) -> Vec<Option<u32>> {
        let live = &self.live;
        let mut chosen = vec![None; rungs.len()];
        if live.is_empty() {
            return chosen;
        }
        // The first reachable rung whose incoming edges may have changed (index into live).
        let start = live.partition_point(|&r| r < from).max(1);
        if self.cost.is_empty() {
            self.cost.push(vec![0.0; nodes[live[0]].0.len()]);
            self.back.push(vec![0; nodes[live[0]].0.len()]);
        }
        let start = start.min(self.cost.len());
        self.cost.truncate(start);
        self.back.truncate(start);
        for k in start..live.len() {
            let (rp, r) = (live[k - 1], live[k]);
            let cost = &self.cost[k - 1];
            let prev = &nodes[rp].0;
            let cur = &nodes[r].0;
            let edge = rungs[r].edge;
            let fallback = rungs[r].joint_fallback && edge == EdgeKind::Linear;
            // Spray directions, for the cost of turning the spray between tilted targets.
            let z_of = |v: &[Node]| -> Vec<Vector3> {
                v.iter().map(|n| n.pose.rotation * Vector3::z()).collect()
            };
            let (z_prev, z_cur) = (z_of(prev), z_of(cur));
            let backoff_weight = BACKOFF_AS_TILT / pivot.max(1e-3);
            let row = |allow_infeasible: bool| -> Vec<(f64, u32)> {
                cur.par_iter()
                    .enumerate()
                    .map(|(ni, n)| {
                        let mut best = (f64::INFINITY, 0u32);
                        for (mi, m) in prev.iter().enumerate() {
                            if !cost[mi].is_finite() {
                                continue;
                            }
                            let mut c = edge_cost(inv_speed, &m.joints, &n.joints)
                                + opts.tilt_cost
                                    * (n.tilt
                                        + (z_cur[ni] - z_prev[mi]).norm()
                                        + backoff_weight
                                            * (n.backoff + (n.backoff - m.backoff).abs()));
                            // Penalties only add: an edge no cheaper than the best so far is
                            // out before the feasibility tests (the same choice, ties
                            // included).
                            if cost[mi] + c >= best.0 {
                                continue;
                            }
                            let linear_ok = linear_feasible(m, n, opts);
                            if !linear_ok && fallback {
                                c += FALLBACK_PENALTY;
                            }
                            let feasible = (edge == EdgeKind::Joint || linear_ok || fallback)
                                && !banned.contains_key(&(r, mi as u32, ni as u32));
                            if !feasible {
                                if !allow_infeasible {
                                    continue;
                                }
                                c += JUMP_PENALTY;
                            }
                            let total = cost[mi] + c;
                            if total < best.0 {
                                best = (total, mi as u32);
                            }
                        }
                        best
                    })
                    .collect()
            };
            let mut res = row(false);
            if res.iter().all(|(c, _)| !c.is_finite()) {
                res = row(true);
            }
            self.cost.push(res.iter().map(|x| x.0).collect());
            self.back.push(res.iter().map(|x| x.1).collect());
        }
        // Best end node, lowest index on ties.
        let mut best = (f64::INFINITY, 0u32);
        for (i, &c) in self.cost[live.len() - 1].iter().enumerate() {
            if c < best.0 {
                best = (c, i as u32);
            }
        }
        let mut idx = best.1;
        for (k, &r) in live.iter().enumerate().rev() {
            chosen[r] = Some(idx);
            idx = self.back[k][idx as usize];
        }
        chosen
    }
}

/// Interpolate the edge from node `a` (at rung `ra`) to node `b` (rung `rb`), with the circle
/// point's rung `arc_mid` for circular halves: joint interpolation for joint edges, Cartesian
/// (line or circle, slerp of the orientation) with nearest-solution IK tracking otherwise.
#[allow(clippy::too_many_arguments, reason = "internal helper of the search")]
fn check_edge(
    ctx: &RobotContext<'_>,
    kind: EdgeKind,
    a: &Node,
    pa: &Pose,
    b: &Node,
    pb: &Pose,
    circle: Option<(Point3, Vector3)>,
    fallback: bool,
    coll: &dyn CollisionCheck,
    opts: &MotionOptions,
) -> EdgeCheck {
    if fallback && kind == EdgeKind::Linear {
        let lin = if linear_feasible(a, b, opts) {
            Some(check_edge(
                ctx, kind, a, pa, b, pb, circle, false, coll, opts,
            ))
        } else {
            None
        };
        return match lin {
            Some(c) if !c.jump => c,
            _ => EdgeCheck {
                as_joint: true,
                ..check_edge(ctx, EdgeKind::Joint, a, pa, b, pb, None, false, coll, opts)
            },
        };
    }
    let dq = a.joints.max_abs_diff(&b.joints);
    let trans = (pb.translation.vector - pa.translation.vector).norm();
    let rot = pa.rotation.angle_to(&pb.rotation);
    let step = opts.check_step.max(1e-4);
    let n = ((dq * opts.arm_radius).max(trans).max(rot * 0.3) / step)
        .ceil()
        .clamp(1.0, 100_000.0) as usize;
    let mut samples = Vec::with_capacity(n + 1);
    let mut poses = Vec::with_capacity(n + 1);
    let mut jump = false;
    if kind == EdgeKind::Joint {
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let mut j = a.joints;
            for i in 0..6 {
                j.0[i] += (b.joints.0[i] - a.joints.0[i]) * t;
            }
            poses.push(ctx.tcp(&j));
            samples.push(j);
        }
    } else {
        let mut cur = a.joints;
        samples.push(cur);
        poses.push(*pa);
        let mut sols = IkSolutions::new();
        for k in 1..n {
            let t = k as f64 / n as f64;
            let pos = match circle {
                Some((c, axis)) => {
                    let u = pa.translation.vector - c.coords;
                    let v = pb.translation.vector - c.coords;
                    let mut ang = axis.dot(&u.cross(&v)).atan2(u.dot(&v));
                    if ang < 0.0 {
                        ang += std::f64::consts::TAU;
                    }
                    let r = UnitQuaternion::from_axis_angle(
                        &rosi_core::math::UnitVector3::new_normalize(axis),
                        ang * t,
                    );
                    c.coords + r * u
                }
                None => pa.translation.vector.lerp(&pb.translation.vector, t),
            };
            let q = pa.rotation.slerp(&pb.rotation, t);
            let pose = Pose::from_parts(pos.into(), q);
            let next = if ctx.ik(&pose, opts, &mut sols).is_ok() {
                sols.iter()
                    .filter(|s| s.conf.cfx == a.conf.cfx)
                    .map(|s| s.joints)
                    .min_by(|x, y| x.max_abs_diff(&cur).total_cmp(&y.max_abs_diff(&cur)))
            } else {
                None
            };
            match next {
                Some(j) if j.max_abs_diff(&cur) <= opts.jump_tolerance => {
                    cur = j;
                }
                _ => {
                    jump = true;
                    break;
                }
            }
            samples.push(cur);
            poses.push(pose);
        }
        if !jump && cur.max_abs_diff(&b.joints) > opts.jump_tolerance {
            jump = true;
        }
        if jump {
            // Keep a joint-interpolated stand-in so timing and trajectory stay defined.
            samples.clear();
            poses.clear();
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let mut j = a.joints;
                for i in 0..6 {
                    j.0[i] += (b.joints.0[i] - a.joints.0[i]) * t;
                }
                poses.push(ctx.tcp(&j));
                samples.push(j);
            }
        } else {
            samples.push(b.joints);
            poses.push(*pb);
        }
    }
    let collision = !coll.motion_free(ctx.index, &samples);
    let what = if collision {
        coll.motion_collision(ctx.index, &samples)
    } else {
        None
    };
    EdgeCheck {
        samples,
        poses,
        jump,
        collision,
        what,
        as_joint: false,
    }
}

/// The TCP frame of a node of a rung.
fn node_pose(rung: &Rung, node: &Node, ctx: &RobotContext<'_>) -> Pose {
    match rung.fixed {
        Some(j) => ctx.tcp(&j),
        None => node.pose,
    }
}

/// The tilts tried for a target without a free configuration, smallest first: (azimuth of the
/// tilt axis in the frame's xy plane, tilt angle), [`MotionOptions::tilt_step`] up to
/// [`MotionOptions::max_tilt`], [`MotionOptions::tilt_azimuths`] directions each.
#[must_use]
pub fn tilts(opts: &MotionOptions) -> Vec<(f64, f64)> {
    tilts_up_to(opts, opts.max_tilt)
}

/// The number of tilt levels ([`MotionOptions::tilt_step`] each) up to `max` (0 when tilting
/// is off).
pub(crate) fn tilt_levels(opts: &MotionOptions, max: f64) -> usize {
    if opts.tilt_step > 0.0 && max > 0.0 {
        (max / opts.tilt_step + 1e-9).floor() as usize
    } else {
        0
    }
}

/// [`tilts`] up to `max` instead of [`MotionOptions::max_tilt`].
fn tilts_up_to(opts: &MotionOptions, max: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    if opts.tilt_azimuths == 0 {
        return out;
    }
    let n = tilt_levels(opts, max);
    for k in 1..=n {
        for i in 0..opts.tilt_azimuths {
            let az = std::f64::consts::TAU * i as f64 / opts.tilt_azimuths as f64;
            out.push((az, opts.tilt_step * k as f64));
        }
    }
    out
}

/// The number of back-off levels ([`MotionOptions::backoff_step`] each) up to
/// [`MotionOptions::max_backoff`] (0 when off).
pub(crate) fn backoff_levels(opts: &MotionOptions) -> usize {
    if opts.backoff_step > 0.0 && opts.max_backoff > 0.0 {
        (opts.max_backoff / opts.backoff_step + 1e-9).floor() as usize
    } else {
        0
    }
}

/// `frame` tilted by `angle` about the axis at `azimuth` in its xy plane, turning about the
/// point `pivot` ahead on its z axis (the aim point stays where it is).
#[must_use]
pub fn tilted(frame: &Pose, pivot: f64, azimuth: f64, angle: f64) -> Pose {
    let axis = rosi_core::math::UnitVector3::new_normalize(Vector3::new(
        azimuth.cos(),
        azimuth.sin(),
        0.0,
    ));
    let about = Translation3::new(0.0, 0.0, pivot);
    frame * about * UnitQuaternion::from_axis_angle(&axis, angle) * about.inverse()
}

/// Choose one configuration per rung: nodes, DP, verification of the chosen edges, banning of
/// failing edges and a new search, at most [`MotionOptions::search_rounds`] times.
#[must_use]
pub fn solve(
    ctx: &RobotContext<'_>,
    rungs: &[Rung],
    coll: &dyn CollisionCheck,
    opts: &MotionOptions,
) -> Solution {
    solve_widened(ctx, rungs, coll, opts, &[])
}

/// [`solve`] where rung `r` also gets the targets tilted by up to `widen[r]` ×
/// [`MotionOptions::tilt_step`] as nodes, next to its own (for targets whose motions collide
/// in every configuration of the untilted frame). Beyond [`MotionOptions::max_tilt`] up to
/// [`MotionOptions::max_tilt_split`].
#[must_use]
pub fn solve_widened(
    ctx: &RobotContext<'_>,
    rungs: &[Rung],
    coll: &dyn CollisionCheck,
    opts: &MotionOptions,
    widen: &[u8],
) -> Solution {
    let nodes = build_nodes(ctx, rungs, coll, opts, widen);
    let inv_speed: [f64; 6] = std::array::from_fn(|i| 1.0 / ctx.model.max_axis_speeds()[i]);
    let mut banned = Banned::new();
    let mut cache: HashMap<(usize, u32, u32), EdgeCheck> = HashMap::new();
    let live: Vec<usize> = (0..rungs.len())
        .filter(|&r| !nodes[r].0.is_empty())
        .collect();
    let mut dp = Dp::new(&nodes);
    let mut chosen = dp.run(0, &nodes, rungs, &inv_speed, &banned, opts, ctx.pivot);
    // Split moves have many more nodes and failing edges: sixteen times the rounds.
    let base_levels = tilt_levels(opts, opts.max_tilt);
    let rounds = if widen.iter().any(|&w| usize::from(w) > base_levels) {
        16 * opts.search_rounds.max(1)
    } else {
        opts.search_rounds.max(1)
    };
    for round in 0..rounds {
        // Edges of the chosen path, checked in parallel (collected in order).
        let pairs: Vec<(usize, usize, u32, u32)> = live
            .windows(2)
            .filter_map(|w| Some((w[0], w[1], chosen[w[0]]?, chosen[w[1]]?)))
            .filter(|&(_, r, m, n)| !cache.contains_key(&(r, m, n)))
            .collect();
        let checks: Vec<EdgeCheck> = pairs
            .par_iter()
            .map(|&(rp, r, m, n)| {
                let a = &nodes[rp].0[m as usize];
                let b = &nodes[r].0[n as usize];
                let pa = node_pose(&rungs[rp], a, ctx);
                let pb = node_pose(&rungs[r], b, ctx);
                let circle = arc_circle(rungs, &nodes, &chosen, r, ctx);
                check_edge(
                    ctx,
                    rungs[r].edge,
                    a,
                    &pa,
                    b,
                    &pb,
                    circle,
                    rungs[r].joint_fallback,
                    coll,
                    opts,
                )
            })
            .collect();
        for (&(_, r, m, n), c) in pairs.iter().zip(checks) {
            cache.insert((r, m, n), c);
        }
        let mut failed = false;
        let mut first_ban = usize::MAX;
        for w in live.windows(2) {
            let (Some(m), Some(n)) = (chosen[w[0]], chosen[w[1]]) else {
                continue;
            };
            let key = (w[1], m, n);
            if let Some(c) = cache.get(&key) {
                if (c.jump || c.collision) && !banned.contains_key(&key) {
                    banned.insert(key, ());
                    failed = true;
                    first_ban = first_ban.min(w[1]);
                }
            }
        }
        if !failed || round + 1 == rounds {
            break;
        }
        chosen = dp.run(
            first_ban, &nodes, rungs, &inv_speed, &banned, opts, ctx.pivot,
        );
    }
    // Every edge of the final path has been checked (from the cache, or now).
    let mut edges = vec![None; rungs.len()];
    for w in live.windows(2) {
        let (Some(m), Some(n)) = (chosen[w[0]], chosen[w[1]]) else {
            continue;
        };
        let key = (w[1], m, n);
        let c = cache.remove(&key).unwrap_or_else(|| {
            let a = &nodes[w[0]].0[m as usize];
            let b = &nodes[w[1]].0[n as usize];
            let circle = arc_circle(rungs, &nodes, &chosen, w[1], ctx);
            check_edge(
                ctx,
                rungs[w[1]].edge,
                a,
                &node_pose(&rungs[w[0]], a, ctx),
                b,
                &node_pose(&rungs[w[1]], b, ctx),
                circle,
                rungs[w[1]].joint_fallback,
                coll,
                opts,
            )
        });
        edges[w[1]] = Some(c);
    }
    let chosen_nodes = chosen
        .iter()
        .enumerate()
        .map(|(r, c)| c.map(|i| nodes[r].0[i as usize]))
        .collect();
    let reasons = nodes.iter().map(|(_, r)| r.clone()).collect();
    Solution {
        chosen: chosen_nodes,
        reasons,
        edges,
    }
}

/// For the halves of a circular move: the circle (centre, axis) through start, circle point and
/// end (the reference frames' positions, which the free rotation does not move).
fn arc_circle(
    rungs: &[Rung],
    nodes: &[RungNodes],
    chosen: &[Option<u32>],
    r: usize,
    _ctx: &RobotContext<'_>,
) -> Option<(Point3, Vector3)> {
    let (s, v, e) = match rungs[r].edge {
        EdgeKind::ArcVia => (r.checked_sub(1)?, r, r + 1),
        EdgeKind::ArcEnd => (r.checked_sub(2)?, r - 1, r),
        _ => return None,
    };
    if e >= rungs.len()
        || [s, v, e]
            .iter()
            .any(|&i| chosen[i].is_none() || nodes[i].0.is_empty())
    {
        return None;
    }
    if rungs[v].edge != EdgeKind::ArcVia || rungs[e].edge != EdgeKind::ArcEnd {
        return None;
    }
    let p = |i: usize| Point3::from(rungs[i].frame.translation.vector);
    let (c, _, n) = circle_through(&p(s), &p(v), &p(e))?;
    Some((c, n))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;

    #[test]
    fn free_angles_cover_the_circle_once() {
        let a = free_angles(&MotionOptions::default());
        assert_eq!(a.len(), 12);
        assert_eq!(a[0], 0.0);
        let narrow = MotionOptions {
            free_angle_max: 45f64.to_radians(),
            free_angle_step: 15f64.to_radians(),
            ..MotionOptions::default()
        };
        assert_eq!(free_angles(&narrow).len(), 7);
    }
}
