//! Complete analytic inverse kinematics (OPW geometry, ABB convention, coupling inside).
//!
//! For a `tool0` pose the solver computes the wrist centre, the two shoulder branches (wrist
//! centre in front of / behind axis 1), the two elbow branches (wrist centre in front of /
//! behind the lower arm) and the two wrist branches (A5 ≥ 0 / A5 < 0): the eight ABB `cfx`
//! classes. Each branch is checked by forward kinematics, converted to ABB angles, and expanded
//! into every whole-turn variant of each axis that fits its range and the coupled limit.
//! Nothing allocates; the result is a fixed-capacity [`IkSolutions`].

use std::f64::consts::{PI, TAU};

use arrayvec::ArrayVec;
use rosi_core::math::{Matrix3, Pose, Vector3};
use serde::{Deserialize, Serialize};

use crate::confdata::{fast_floor, quadrant, ConfData};
use crate::error::IkError;
use crate::fk::{ArmTrig, Frame};
use crate::joints::{AxisRange, Joints};
use crate::model::RobotModel;

/// Capacity of [`IkSolutions`]: 8 branches × at most 12 turn variants (axis 1 at ±180°,
/// axis 4 at ±200°, axis 6 at ±400° on the IRB 2400). Models whose limits could need more are
/// rejected by [`RobotModel::with_joint_limits`].
pub const MAX_IK_SOLUTIONS: usize = 96;

/// All solutions of one IK query, in a fixed-capacity vector (no allocation).
pub type IkSolutions = ArrayVec<IkSolution, MAX_IK_SOLUTIONS>;

/// Singularity flags of a solution (each near-singular within [`IkOptions`] tolerances).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Singularity {
    /// Axis 5 near 0: axes 4 and 6 align; only `A4 + A6` is fixed by the pose.
    pub wrist: bool,
    /// Wrist centre near axis 1: axis 1 is (nearly) free.
    pub shoulder: bool,
    /// Elbow stretched or folded: the two elbow branches meet.
    pub elbow: bool,
}

impl Singularity {
    /// `true` when any flag is set.
    #[must_use]
    pub fn any(&self) -> bool {
        self.wrist || self.shoulder || self.elbow
    }
}

/// One inverse-kinematics solution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IkSolution {
    /// ABB controller joint angles (radians).
    pub joints: Joints,
    /// Its ABB confdata.
    pub conf: ConfData,
    /// Singularity flags.
    pub singularity: Singularity,
}

/// Tolerances and free-angle choices of the IK solver.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IkOptions {
    /// A solution is flagged singular when `|sin A5|` (wrist) or `|cos|` of the elbow angle
    /// from the stretched line (elbow) is below this. Default `1e-3` (about 0.057°).
    pub singular_tol: f64,
    /// A solution is flagged shoulder-singular when the wrist centre is closer to axis 1 than
    /// this (metres). Default `1e-3`.
    pub shoulder_singular_tol_m: f64,
    /// Below this `|sin A5|` the pose does not fix A4 and A6 separately: A4 is set to
    /// `wrist_free_j4_rad` (the flipped branch gets `+π`) and A6 takes the rest. The resulting
    /// orientation error is at most this value. Default `1e-12`.
    pub wrist_free_tol: f64,
    /// The A4 value chosen at an exact wrist singularity (radians). Default 0.
    pub wrist_free_j4_rad: f64,
    /// Below this distance of the wrist centre from axis 1 (metres) A1 is set to
    /// `shoulder_free_j1_rad` (the rear branch gets `+π`). Default `1e-12`.
    pub shoulder_free_tol_m: f64,
    /// The A1 value chosen when the wrist centre lies on axis 1 (radians). Default 0.
    pub shoulder_free_j1_rad: f64,
    /// How far (metres) the wrist centre may lie outside the reachable shell and still be
    /// treated as on its boundary. Default `1e-10`.
    pub reach_tol_m: f64,
    /// Tolerance on every joint and coupled limit (radians). Default `1e-9`.
    pub limit_tol_rad: f64,
    /// Largest accepted position error of the FK check (metres). Default `1e-9` (1e-6 mm).
    pub verify_tol_m: f64,
    /// Largest accepted rotation-matrix entry error of the FK check (≈ radians). Default `1e-9`.
    pub verify_tol_rot: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            singular_tol: 1e-3,
            shoulder_singular_tol_m: 1e-3,
            wrist_free_tol: 1e-12,
            wrist_free_j4_rad: 0.0,
            shoulder_free_tol_m: 1e-12,
            shoulder_free_j1_rad: 0.0,
            reach_tol_m: 1e-10,
            limit_tol_rad: 1e-9,
            verify_tol_m: 1e-9,
            verify_tol_rot: 1e-9,
        }
    }
}

/// The solution of `solutions` with confdata `conf`, the first if several match.
#[must_use]
pub fn find_conf(solutions: &[IkSolution], conf: ConfData) -> Option<&IkSolution> {
    solutions.iter().find(|s| s.conf == conf)
}

/// Wrap into (−π, π].
#[inline]
fn wrap(a: f64) -> f64 {
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// Every `a + 2πk` inside `r` (widened by `tol`), ascending.
#[inline]
fn turns(a: f64, r: &AxisRange, tol: f64) -> ArrayVec<f64, 4> {
    let mut out = ArrayVec::new();
    let k0 = -fast_floor((a - r.min + tol) / TAU);
    let mut k = k0;
    loop {
        let v = a + k * TAU;
        if v > r.max + tol || out.is_full() {
            break;
        }
        out.push(v);
        k += 1.0;
    }
    out
}

/// The distance of `a` (mod 2π) to the range.
fn turn_violation(a: f64, r: &AxisRange) -> f64 {
    let mid = 0.5 * (r.min + r.max);
    let k = ((mid - a) / TAU).round();
    let v = a + k * TAU;
    r.violation(v)
        .min(r.violation(v - TAU))
        .min(r.violation(v + TAU))
}

/// Why branches failed, for the error of an empty result.
#[derive(Default)]
struct Failures {
    reach: Option<f64>,
    joint: Option<(f64, IkError)>,
    coupled: Option<(f64, IkError)>,
    internal: Option<IkError>,
}

fn keep_min(slot: &mut Option<(f64, IkError)>, score: f64, e: IkError) {
    if slot.as_ref().is_none_or(|(s, _)| score < *s) {
        *slot = Some((score, e));
    }
}

impl Failures {
    /// Axis `i` cannot take `value` (mod 2π) within `r`.
    fn axis(&mut self, i: usize, value: f64, r: &AxisRange) {
        let k = ((0.5 * (r.min + r.max) - value) / TAU).round();
        let e = IkError::JointLimit {
            axis: i as u8 + 1,
            value_rad: value + k * TAU,
            min_rad: r.min,
            max_rad: r.max,
        };
        keep_min(&mut self.joint, turn_violation(value, r), e);
    }

    fn into_error(self) -> IkError {
        if let Some(e) = self.internal {
            e
        } else if let Some((_, e)) = self.coupled {
            e
        } else if let Some((_, e)) = self.joint {
            e
        } else {
            IkError::OutOfReach {
                excess_m: self.reach.unwrap_or(0.0),
            }
        }
    }
}

impl RobotModel {
    /// Every IK solution for a `tool0` pose in the base frame, with default [`IkOptions`].
    ///
    /// # Errors
    /// [`IkError::OutOfReach`], [`IkError::JointLimit`], [`IkError::CoupledLimit`] when no
    /// solution exists (saying which constraint stops it), [`IkError::NonFinitePose`] for NaN or
    /// infinite input.
    ///
    /// # Examples
    /// ```
    /// use rosi_robot::{Joints, RobotModel};
    /// let m = RobotModel::irb2400_16();
    /// let q = Joints::from_degrees([10.0, 20.0, 15.0, 30.0, 45.0, -60.0]);
    /// let sols = m.inverse(&m.forward(&q))?;
    /// assert!(sols.iter().any(|s| s.joints.max_abs_diff(&q) < 1e-9));
    /// assert!(sols.iter().all(|s| m.within_limits(&s.joints, 1e-9)));
    /// # Ok::<(), rosi_robot::IkError>(())
    /// ```
    pub fn inverse(&self, tool0: &Pose) -> Result<IkSolutions, IkError> {
        let mut out = IkSolutions::new();
        self.inverse_into(tool0, &IkOptions::default(), &mut out)?;
        Ok(out)
    }

    /// [`RobotModel::inverse`] with explicit options.
    ///
    /// # Errors
    /// As [`RobotModel::inverse`].
    pub fn inverse_with(&self, tool0: &Pose, opts: &IkOptions) -> Result<IkSolutions, IkError> {
        let mut out = IkSolutions::new();
        self.inverse_into(tool0, opts, &mut out)?;
        Ok(out)
    }

    /// Every IK solution for a TCP pose in the base frame; `tool` is the TCP in `tool0`.
    ///
    /// # Errors
    /// As [`RobotModel::inverse`].
    pub fn inverse_tcp(
        &self,
        tcp: &Pose,
        tool: &Pose,
        opts: &IkOptions,
    ) -> Result<IkSolutions, IkError> {
        self.inverse_with(&(tcp * tool.inverse()), opts)
    }

    /// Every IK solution for a TCP pose in the world, for a robot whose base frame is `base`.
    ///
    /// # Errors
    /// As [`RobotModel::inverse`].
    pub fn inverse_world(
        &self,
        base: &Pose,
        tcp: &Pose,
        tool: &Pose,
        opts: &IkOptions,
    ) -> Result<IkSolutions, IkError> {
        self.inverse_with(&(base.inverse() * tcp * tool.inverse()), opts)
    }

    /// The solution with confdata `conf`.
    ///
    /// # Errors
    /// [`IkError::NoMatchingConf`] when the pose is reachable but not in that configuration,
    /// otherwise as [`RobotModel::inverse`].
    pub fn inverse_conf(
        &self,
        tool0: &Pose,
        conf: ConfData,
        opts: &IkOptions,
    ) -> Result<IkSolution, IkError> {
        let sols = self.inverse_with(tool0, opts)?;
        find_conf(&sols, conf)
            .copied()
            .ok_or(IkError::NoMatchingConf { requested: conf })
    }

    /// The allocation-free core: clears `out` and fills it with every solution, ordered by
    /// branch (= `cfx` 0…7 away from singularities), then ascending A1, A2/A3, A4, A5, A6.
    ///
    /// Branches are pruned as early as possible: axis 1 before the elbow, axes 2/3 and the
    /// coupled limit before the wrist, axes 4–6 before the FK check.
    ///
    /// # Errors
    /// As [`RobotModel::inverse`]; `out` is then empty.
    pub fn inverse_into(
        &self,
        tool0: &Pose,
        opts: &IkOptions,
        out: &mut IkSolutions,
    ) -> Result<(), IkError> {
        out.clear();
        let q = tool0.rotation.quaternion();
        if !(tool0.translation.vector.iter().all(|c| c.is_finite())
            && q.coords.iter().all(|c| c.is_finite()))
        {
            return Err(IkError::NonFinitePose);
        }
        let target = Frame::from_pose(tool0);
        let o = &self.opw;
        let r = &target.rot;
        // Flange frame (x along the forearm at zero): columns tool0.z, tool0.y, −tool0.x.
        #[rustfmt::skip]
        let r0e = Matrix3::new(
            r[(0, 2)], r[(0, 1)], -r[(0, 0)],
            r[(1, 2)], r[(1, 1)], -r[(1, 0)],
            r[(2, 2)], r[(2, 1)], -r[(2, 0)],
        );
        let wc: Vector3 = target.pos - r.column(2) * o.c4;
        let rho2 = wc.x * wc.x + wc.y * wc.y;
        let mut fail = Failures::default();
        if rho2 < o.b * o.b {
            let excess = o.b.abs() - rho2.sqrt();
            if excess > opts.reach_tol_m {
                return Err(IkError::OutOfReach { excess_m: excess });
            }
        }
        let tol = opts.limit_tol_rad;
        let lim = &self.limits;
        let s = (rho2 - o.b * o.b).max(0.0).sqrt();
        let shoulder_singular = rho2.sqrt() < opts.shoulder_singular_tol_m;
        let (c2l, k) = (o.c2, self.k);
        let kmax = c2l + k;
        let kmin = (c2l - k).abs();
        let phi_wc = wc.y.atan2(wc.x);
        for back in [false, true] {
            let t1 = if s < opts.shoulder_free_tol_m {
                wrap(opts.shoulder_free_j1_rad + if back { PI } else { 0.0 })
            } else {
                let rr = if back { -s } else { s };
                wrap(phi_wc - o.b.atan2(rr))
            };
            let (s1, c1) = t1.sin_cos();
            let rproj = wc.x * c1 + wc.y * s1;
            let dx = rproj - o.a1;
            let dz = wc.z - o.c1;
            let d2 = dx * dx + dz * dz;
            let d = d2.sqrt();
            if d > kmax + opts.reach_tol_m {
                fail.reach = Some(fail.reach.map_or(d - kmax, |e: f64| e.min(d - kmax)));
                continue;
            }
            if d < kmin - opts.reach_tol_m {
                fail.reach = Some(fail.reach.map_or(kmin - d, |e: f64| e.min(kmin - d)));
                continue;
            }
            // Reachable: now the axis-1 limit decides.
            let v1 = turns(t1, &lim[0], tol);
            if v1.is_empty() {
                fail.axis(0, t1, &lim[0]);
                continue;
            }
            let den = 2.0 * c2l * k;
            let s3 = ((c2l * c2l + k * k - d2) / den).clamp(-1.0, 1.0);
            let c3 = ((kmax * kmax - d2).max(0.0) * (d2 - kmin * kmin).max(0.0)).sqrt() / den;
            let elbow_singular = c3 < opts.singular_tol;
            for behind in [false, true] {
                if behind && c3 == 0.0 {
                    continue; // stretched exactly: both elbow branches coincide
                }
                let ca = if behind { -c3 } else { c3 };
                let st3 = s3 * self.cos_psi - ca * self.sin_psi;
                let ct3 = ca * self.cos_psi + s3 * self.sin_psi;
                let t3 = st3.atan2(ct3);
                let d0x = o.c3 * ct3 - o.a2 * st3;
                let d0z = c2l - o.c3 * st3 - o.a2 * ct3;
                let st2 = dx * d0z - dz * d0x;
                let ct2 = dx * d0x + dz * d0z;
                let t2 = st2.atan2(ct2);
                let j3 = if self.parallel_bar { wrap(t3 + t2) } else { t3 };
                let v2 = turns(t2, &lim[1], tol);
                let v3 = turns(j3, &lim[2], tol);
                if v2.is_empty() || v3.is_empty() {
                    if v2.is_empty() {
                        fail.axis(1, t2, &lim[1]);
                    }
                    if v3.is_empty() {
                        fail.axis(2, j3, &lim[2]);
                    }
                    continue;
                }
                let pairs = self.coupled_pairs(&v2, &v3, tol, &mut fail);
                if pairs.is_empty() {
                    continue;
                }
                let n = (st2 * st2 + ct2 * ct2).sqrt();
                let (st2, ct2) = if n > 0.0 {
                    (st2 / n, ct2 / n)
                } else {
                    t2.sin_cos()
                };
                let sp = st2 * ct3 + ct2 * st3;
                let cp = ct2 * ct3 - st2 * st3;
                // M = Ry(−φ)·Rz(−θ1)·R0e = Rx(θ4)·Ry(θ5)·Rx(θ6).
                let a0 = r0e.row(0) * c1 + r0e.row(1) * s1;
                let m1 = r0e.row(1) * c1 - r0e.row(0) * s1;
                let a2 = r0e.row(2);
                let m0 = a0 * cp - a2 * sp;
                let m2 = a0 * sp + a2 * cp;
                let sb = (m1[0] * m1[0] + m2[0] * m2[0]).sqrt();
                let (t4, s4, c4) = if sb < opts.wrist_free_tol {
                    let t4 = wrap(opts.wrist_free_j4_rad);
                    let (s4, c4) = t4.sin_cos();
                    (t4, s4, c4)
                } else {
                    (m1[0].atan2(-m2[0]), m1[0] / sb, -m2[0] / sb)
                };
                let n1 = m1 * c4 + m2 * s4;
                let n2 = m2 * c4 - m1 * s4;
                let mut t5 = (-n2[0]).atan2(m0[0]);
                if sb < opts.wrist_free_tol && t5.abs() < opts.wrist_free_tol {
                    t5 = 0.0; // exact wrist singularity: no sign noise in A5 (cfx bit 0)
                }
                let t6 = (-n1[2]).atan2(n1[1]);
                let sing = Singularity {
                    wrist: sb < opts.singular_tol, // sb = |sin A5|
                    shoulder: shoulder_singular,
                    elbow: elbow_singular,
                };
                // cfx bits of the arm (as `RobotModel::confdata`; recomputed from the
                // joints where the branch sits on a boundary).
                let arm_bits = if rproj.abs() > 1e-9 && ca.abs() > 1e-9 {
                    4 * u8::from(rproj < 0.0) + 2 * u8::from(ca < 0.0)
                } else {
                    let (rw, _) = self.planar_wrist(t2, t3);
                    4 * u8::from(rw < 0.0) + 2 * u8::from((t3 + self.psi).cos() < 0.0)
                };
                let arm_trig = ArmTrig {
                    s1,
                    c1,
                    sc2: t2.sin_cos(),
                    scp: (t2 + t3).sin_cos(),
                };
                for flip in [false, true] {
                    let serial = if flip {
                        [t1, t2, t3, wrap(t4 + PI), -t5, wrap(t6 + PI)]
                    } else {
                        [t1, t2, t3, t4, t5, t6]
                    };
                    let branch = Branch {
                        v1: &v1,
                        pairs: &pairs,
                        arm_bits,
                        sing,
                        arm_trig,
                    };
                    self.expand_wrist(&serial, &branch, &target, opts, &mut fail, out);
                }
            }
        }
        if out.is_empty() {
            Err(fail.into_error())
        } else {
            Ok(())
        }
    }

    /// The (A2, A3) turn pairs inside the coupled limit; records the failure when none is.
    #[inline]
    fn coupled_pairs(
        &self,
        v2: &ArrayVec<f64, 4>,
        v3: &ArrayVec<f64, 4>,
        tol: f64,
        fail: &mut Failures,
    ) -> ArrayVec<(f64, f64), 4> {
        let mut pairs = ArrayVec::new();
        for &j2 in v2 {
            for &j3 in v3 {
                match self.coupled {
                    Some(c) if !c.contains(j2, j3, tol) => {
                        let dd = j3 - j2;
                        let viol = (c.min - dd).max(dd - c.max);
                        let e = IkError::CoupledLimit {
                            j3_minus_j2_rad: dd,
                            min_rad: c.min,
                            max_rad: c.max,
                        };
                        keep_min(&mut fail.coupled, viol, e);
                    }
                    _ => {
                        if !pairs.is_full() {
                            pairs.push((j2, j3));
                        }
                    }
                }
            }
        }
        pairs
    }

    /// Check the wrist axes of one branch and the FK, then push its turn variants.
    #[inline]
    fn expand_wrist(
        &self,
        serial: &[f64; 6],
        branch: &Branch<'_>,
        target: &Frame,
        opts: &IkOptions,
        fail: &mut Failures,
        out: &mut IkSolutions,
    ) {
        let tol = opts.limit_tol_rad;
        let lim = &self.limits;
        let v4 = turns(serial[3], &lim[3], tol);
        let v5 = turns(serial[4], &lim[4], tol);
        let v6 = turns(serial[5], &lim[5], tol);
        if v4.is_empty() || v5.is_empty() || v6.is_empty() {
            for (i, v) in [(3, &v4), (4, &v5), (5, &v6)] {
                if v.is_empty() {
                    fail.axis(i, serial[i], &lim[i]);
                }
            }
            return;
        }
        // FK check of the branch (its turn variants differ only by whole turns).
        let got = self.fk_serial_arm(serial, &branch.arm_trig);
        let dp = (got.pos - target.pos).norm();
        let dr = (got.rot - target.rot).abs().max();
        if !(dp <= opts.verify_tol_m && dr <= opts.verify_tol_rot) {
            fail.internal = Some(IkError::Internal {
                position_m: dp,
                rotation: dr,
            });
            return;
        }
        for &j1 in branch.v1 {
            let cf1 = quadrant(j1);
            for &(j2, j3) in branch.pairs {
                for &j4 in &v4 {
                    let cf4 = quadrant(j4);
                    for &j5 in &v5 {
                        let cfx = branch.arm_bits + u8::from(j5 < 0.0);
                        for &j6 in &v6 {
                            let sol = IkSolution {
                                joints: Joints([j1, j2, j3, j4, j5, j6]),
                                conf: ConfData {
                                    cf1,
                                    cf4,
                                    cf6: quadrant(j6),
                                    cfx,
                                },
                                singularity: branch.sing,
                            };
                            if out.try_push(sol).is_err() {
                                return; // capacity is guaranteed by the model's limit check
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The arm part of one IK branch, shared by its two wrist solutions.
struct Branch<'a> {
    v1: &'a ArrayVec<f64, 4>,
    pairs: &'a ArrayVec<(f64, f64), 4>,
    arm_bits: u8,
    sing: Singularity,
    /// sin/cos of this branch's θ1, θ2, θ2 + θ3 (from those angle values, for the FK check).
    arm_trig: ArmTrig,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotModelId;

    #[test]
    fn turns_enumerates_whole_turns() {
        let r = AxisRange::from_degrees(-400.0, 400.0);
        let v = turns(0.0, &r, 1e-9);
        assert_eq!(v.len(), 3);
        assert!((v[0] + TAU).abs() < 1e-15 && v[1] == 0.0 && (v[2] - TAU).abs() < 1e-15);
        let r = AxisRange::from_degrees(-60.0, 65.0);
        assert!(turns(1.2, &r, 1e-9).is_empty());
        assert_eq!(turns(-1.0, &r, 1e-9).as_slice(), &[-1.0]);
    }

    #[test]
    fn zero_pose_round_trip_with_free_wrist() {
        for id in RobotModelId::ALL {
            let m = RobotModel::from_id(id);
            let sols = m.inverse(&m.forward(&Joints::ZERO)).unwrap();
            let hit = sols
                .iter()
                .find(|s| s.joints.max_abs_diff(&Joints::ZERO) < 1e-12)
                .unwrap();
            assert!(hit.singularity.wrist);
            assert_eq!(hit.conf, ConfData::new(0, 0, 0, 0));
        }
    }

    #[test]
    fn out_of_reach_says_by_how_much() {
        let m = RobotModel::irb2400_16();
        let p = Pose::translation(3.0, 0.0, 1.0);
        match m.inverse(&p) {
            Err(IkError::OutOfReach { excess_m }) => assert!(excess_m > 1.0 && excess_m < 2.0),
            other => panic!("{other:?}"),
        }
        let nan = Pose::translation(f64::NAN, 0.0, 1.0);
        assert_eq!(m.inverse(&nan), Err(IkError::NonFinitePose));
    }
}
