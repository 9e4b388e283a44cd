//! Motion checks: joint interpolation (MoveJ / MoveAbsJ) and Cartesian paths (MoveL / MoveC)
//! given as joint vectors or as a closure, sampled so that no body point moves more than
//! [`CollisionOptions::max_step_m`](crate::CollisionOptions::max_step_m) between samples.
//!
//! The travel of any body point between joint vectors `a` and `b` on the straight joint-space
//! line is at most `Σᵢ Rᵢ·|Δsᵢ|` over the serial axes, where `Rᵢ` bounds the distance of every
//! point distal to axis *i* from that axis over all configurations (sum of the link offsets
//! plus the shape extents). Samples are checked with half a step added to the clearance
//! (a whole step between two moving bodies of the same robot), so a configuration between two
//! samples that violates the clearance is found at one of them.

use rosi_robot::Joints;

use crate::scene::{Collision, Placed, RobotIndex, Scene};

/// Why a motion is not collision-free.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum MotionFault {
    /// A sample collides.
    Collision {
        /// Path parameter of the sample, 0 (start) to 1 (end).
        s: f64,
        /// The joints at the sample.
        joints: Joints,
        /// What collided.
        collision: Collision,
    },
    /// The path closure gave no joints (no IK solution) at `s`.
    Unreachable {
        /// Path parameter.
        s: f64,
    },
    /// The path closure's joints jump near `s` (e.g. a configuration change) so the motion
    /// cannot be sampled finely enough.
    Discontinuous {
        /// Path parameter.
        s: f64,
    },
}

/// The answer of a motion check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionCheck {
    /// The first fault along the motion, `None` when the whole motion is free.
    pub fault: Option<MotionFault>,
    /// The number of poses checked.
    pub samples: usize,
}

impl MotionCheck {
    /// `true` when no fault was found.
    #[must_use]
    pub fn is_free(&self) -> bool {
        self.fault.is_none()
    }
}

/// Bisection depth limit of [`Scene::check_motion_fn`] (intervals of 2⁻¹⁶).
const MAX_DEPTH: u32 = 16;

impl Scene {
    /// An upper bound of how far any point of any body of `robot` (and its nozzle centre)
    /// travels on the straight joint-space line from `a` to `b` (m).
    ///
    /// # Panics
    /// When `robot` is not a robot of this scene.
    #[must_use]
    pub fn travel_bound(&self, robot: RobotIndex, a: &Joints, b: &Joints) -> f64 {
        let e = &self.robots[robot.get()];
        let sa = e.model.to_serial(a);
        let sb = e.model.to_serial(b);
        (0..6).map(|i| e.reach[i] * (sb[i] - sa[i]).abs()).sum()
    }

    /// Check the joint-interpolated motion (MoveJ / MoveAbsJ) from `from` to `to`, the other
    /// robot waiting at home; both ends are checked too.
    ///
    /// # Panics
    /// When `robot` is not a robot of this scene.
    #[must_use]
    pub fn check_motion(&self, robot: RobotIndex, from: &Joints, to: &Joints) -> MotionCheck {
        self.check_path(robot, &[*from, *to])
    }

    /// Check a path given as joint vectors at successive points (a Cartesian MoveL / MoveC the
    /// caller solved by IK at a fine enough spacing, or a chain of joint moves), interpolating
    /// in joint space between consecutive vectors; `s` in a fault runs from 0 at the first to 1
    /// at the last vector. The other robot waits at home.
    ///
    /// # Panics
    /// When `robot` is not a robot of this scene.
    #[must_use]
    pub fn check_path(&self, robot: RobotIndex, path: &[Joints]) -> MotionCheck {
        self.check_path_inner(robot, path, None)
    }

    /// [`Scene::check_path`] with the other robot at `other_joints`.
    ///
    /// # Panics
    /// When `robot` is not a robot of this scene.
    #[must_use]
    pub fn check_path_with(
        &self,
        robot: RobotIndex,
        path: &[Joints],
        other_joints: &Joints,
    ) -> MotionCheck {
        let other = self
            .robots
            .iter()
            .enumerate()
            .find(|(i, _)| *i != robot.get())
            .map(|(_, r)| r.place(other_joints));
        self.check_path_inner(robot, path, other.as_ref())
    }

    fn check_path_inner(
        &self,
        robot: RobotIndex,
        path: &[Joints],
        other: Option<&Placed>,
    ) -> MotionCheck {
        let mut samples = 0;
        let step = self.opts.max_step_m;
        let extra = 0.5 * step;
        let segs = path.len().saturating_sub(1).max(1) as f64;
        let entry = &self.robots[robot.get()];
        let check = |s: f64, j: Joints, samples: &mut usize| {
            *samples += 1;
            let placed = entry.place(&j);
            self.check_placed(robot, &placed, other, extra)
                .map(|collision| MotionFault::Collision {
                    s,
                    joints: j,
                    collision,
                })
        };
        let Some(first) = path.first() else {
            return MotionCheck {
                fault: None,
                samples: 0,
            };
        };
        if let Some(f) = check(0.0, *first, &mut samples) {
            return MotionCheck {
                fault: Some(f),
                samples,
            };
        }
        for (i, w) in path.windows(2).enumerate() {
            let (a, b) = (&w[0], &w[1]);
            let n = (self.travel_bound(robot, a, b) / step).ceil().max(1.0);
            // n is a finite count of samples (travel ≤ a few metres, step ≥ 1 µm in practice).
            let n_int = n as usize;
            for k in 1..=n_int {
                let t = k as f64 / n;
                let j = lerp(a, b, t);
                if let Some(f) = check((i as f64 + t) / segs, j, &mut samples) {
                    return MotionCheck {
                        fault: Some(f),
                        samples,
                    };
                }
            }
        }
        MotionCheck {
            fault: None,
            samples,
        }
    }

    /// Check a Cartesian motion given by `joints_at(s)` for `s` in [0, 1] (IK along the
    /// MoveL / MoveC path, `None` where it has no solution). The interval is bisected until the
    /// travel bound between neighbouring samples is within the step, then every sample is
    /// checked; between samples the motion is taken as joint-linear, which the bisection makes
    /// exact to the step. The other robot waits at home.
    ///
    /// # Panics
    /// When `robot` is not a robot of this scene.
    pub fn check_motion_fn(
        &self,
        robot: RobotIndex,
        joints_at: impl Fn(f64) -> Option<Joints>,
    ) -> MotionCheck {
        let step = self.opts.max_step_m;
        let mut samples = 0usize;
        let done = |fault, samples| MotionCheck {
            fault: Some(fault),
            samples,
        };
        let entry = &self.robots[robot.get()];
        let check = |s: f64, j: &Joints| {
            let placed = entry.place(j);
            self.check_placed(robot, &placed, None, 0.5 * step)
                .map(|collision| MotionFault::Collision {
                    s,
                    joints: *j,
                    collision,
                })
        };
        let Some(q0) = joints_at(0.0) else {
            return done(MotionFault::Unreachable { s: 0.0 }, 0);
        };
        let Some(q1) = joints_at(1.0) else {
            return done(MotionFault::Unreachable { s: 1.0 }, 0);
        };
        samples += 1;
        if let Some(f) = check(0.0, &q0) {
            return done(f, samples);
        }
        let (mut s0, mut j0) = (0.0, q0);
        let mut stack = vec![(1.0, q1, 0u32)];
        while let Some((s1, j1, depth)) = stack.pop() {
            let travel = self.travel_bound(robot, &j0, &j1);
            if travel > step && depth < MAX_DEPTH {
                let sm = 0.5 * (s0 + s1);
                let Some(jm) = joints_at(sm) else {
                    return done(MotionFault::Unreachable { s: sm }, samples);
                };
                stack.push((s1, j1, depth + 1));
                stack.push((sm, jm, depth + 1));
                continue;
            }
            if travel > step {
                // Still more than a step apart on an interval of 2⁻¹⁶: a jump, unless it is
                // small enough to sample joint-linearly.
                if travel > 64.0 * step {
                    return done(MotionFault::Discontinuous { s: s0 }, samples);
                }
                let n = (travel / step).ceil();
                for k in 1..n as usize {
                    let t = k as f64 / n;
                    samples += 1;
                    if let Some(f) = check(s0 + (s1 - s0) * t, &lerp(&j0, &j1, t)) {
                        return done(f, samples);
                    }
                }
            }
            samples += 1;
            if let Some(f) = check(s1, &j1) {
                return done(f, samples);
            }
            s0 = s1;
            j0 = j1;
        }
        MotionCheck {
            fault: None,
            samples,
        }
    }
}

/// Joint-space interpolation `a + (b − a)·t`.
#[must_use]
pub fn lerp(a: &Joints, b: &Joints, t: f64) -> Joints {
    let mut j = a.0;
    for (x, y) in j.iter_mut().zip(b.0.iter()) {
        *x += (y - *x) * t;
    }
    Joints(j)
}
