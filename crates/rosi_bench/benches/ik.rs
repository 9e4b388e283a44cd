//! Complete inverse kinematics per pose: `rosi_robot` (8 branches, every whole-turn variant in
//! the limits incl. the coupled limit, FK-checked, confdata) against `rs-opw-kinematics` on the
//! same poses (its `inverse`, which FK-checks its 8 branches; with the axis limits as its
//! `Constraints`, and its `Parallelogram` wrapper on the IRB 2400/4400). rs-opw enumerates no
//! turn variants and computes no confdata, so its work is a subset of ours.
#![expect(
    missing_docs,
    reason = "criterion_main! generates an undocumented main"
)]

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rosi_core::math::Pose;
use rosi_robot::{IkOptions, IkSolutions, Joints, RobotModel, RobotModelId};
use rs_opw_kinematics::constraints::Constraints;
use rs_opw_kinematics::glam::{DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::{Kinematics, Pose as OpwPose, J2, J3};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parallelogram::Parallelogram;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

const POSES: usize = 1000;

/// Deterministic poses: FK of seeded random joints inside the limits and the coupled limit.
fn poses(m: &RobotModel) -> Vec<Pose> {
    let mut state = 0x2545_F491_4F6C_DD1D_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let l = *m.joint_limits();
    let mut out = Vec::with_capacity(POSES);
    while out.len() < POSES {
        let q = Joints(std::array::from_fn(|i| l[i].min + next() * l[i].width()));
        if m.within_limits(&q, 0.0) {
            out.push(m.forward(&q));
        }
    }
    out
}

fn reference(m: &RobotModel) -> Arc<dyn Kinematics> {
    let o = m.opw();
    let p = Parameters {
        a1: o.a1,
        a2: o.a2,
        b: o.b,
        c1: o.c1,
        c2: o.c2,
        c3: o.c3,
        c4: o.c4,
        offsets: [0.0, 0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0],
        sign_corrections: [1; 6],
        dof: 6,
    };
    let l = m.joint_limits();
    let mut from: [f64; 6] = std::array::from_fn(|i| l[i].min);
    let mut to: [f64; 6] = std::array::from_fn(|i| l[i].max);
    if m.has_parallel_bar() {
        // rs-opw checks constraints on the serial angle; leave serial axis 3 open there.
        from[2] = -std::f64::consts::PI;
        to[2] = std::f64::consts::PI;
    }
    let serial: Arc<dyn Kinematics> = Arc::new(OPWKinematics::new_with_constraints(
        p,
        Constraints::new(from, to, 0.0),
    ));
    if m.has_parallel_bar() {
        Arc::new(Parallelogram {
            robot: serial,
            scaling: 1.0,
            driven: J2,
            coupled: J3,
        })
    } else {
        serial
    }
}

fn to_opw(p: &Pose) -> OpwPose {
    let t = p.translation.vector;
    let q = p.rotation;
    OpwPose::from_parts(
        DVec3::new(t.x, t.y, t.z),
        DQuat::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn bench_ik(c: &mut Criterion) {
    let mut group = c.benchmark_group("ik_complete_per_pose");
    group.throughput(Throughput::Elements(POSES as u64));
    for id in RobotModelId::ALL {
        let m = RobotModel::from_id(id);
        let ps = poses(&m);
        let opts = IkOptions::default();
        let mut out = IkSolutions::new();
        group.bench_with_input(BenchmarkId::new("rosi_robot", id.as_str()), &ps, |b, ps| {
            b.iter(|| {
                let mut n = 0usize;
                for p in ps {
                    if m.inverse_into(black_box(p), &opts, &mut out).is_ok() {
                        n += out.len();
                    }
                }
                n
            });
        });
        group.bench_with_input(
            BenchmarkId::new("rosi_robot_alloc_result", id.as_str()),
            &ps,
            |b, ps| {
                b.iter(|| {
                    ps.iter()
                        .map(|p| m.inverse(black_box(p)).map_or(0, |s| s.len()))
                        .sum::<usize>()
                });
            },
        );
        let r = reference(&m);
        let ops: Vec<OpwPose> = ps.iter().map(to_opw).collect();
        group.bench_with_input(
            BenchmarkId::new("rs_opw_kinematics", id.as_str()),
            &ops,
            |b, ops| {
                b.iter(|| {
                    ops.iter()
                        .map(|p| r.inverse(black_box(p)).len())
                        .sum::<usize>()
                });
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench_ik);
criterion_main!(benches);
