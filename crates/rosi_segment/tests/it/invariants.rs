//! The laws of every segmentation, on every built-in shape and under random options.

use proptest::prelude::*;
use rosi_core::units::deg;
use rosi_segment::SegmentOptions;
use rosi_shapes::ShapeKind;

use crate::{check, run, shape, sphere};

#[test]
fn every_builtin_shape_segments_into_discs() {
    for kind in ShapeKind::ALL {
        for target in [600, 6_000] {
            let mesh = shape(kind, target);
            let opts = SegmentOptions::default();
            let (seg, _) = run(&mesh, &opts);
            assert!(!seg.patches.is_empty(), "{kind}");
            if let Err(e) = check(&mesh, &seg, &opts) {
                panic!("{kind} at {target}: {e}");
            }
        }
    }
}

#[test]
fn segmentation_is_deterministic() {
    for kind in [
        ShapeKind::Demonstrator,
        ShapeKind::PlateHoles,
        ShapeKind::Torus,
    ] {
        let mesh = shape(kind, 3_000);
        let opts = SegmentOptions::default();
        let (a, wa) = run(&mesh, &opts);
        let (b, wb) = run(&mesh, &opts);
        assert_eq!(a, b, "{kind}");
        assert_eq!(wa.items(), wb.items());
    }
}

#[test]
fn a_sphere_splits_into_patches_within_90_degrees() {
    let mesh = sphere(0.1, 24, 48);
    // A sphere touching the table: its south-pole fan lies within the contact band, so hold it
    // above the table to paint all of it.
    let opts = SegmentOptions {
        down_facing_limit: None,
        table_height: Some(-1.0),
        ..SegmentOptions::default()
    };
    let (seg, _) = run(&mesh, &opts);
    assert!(seg.patches.len() >= 2, "{}", seg.patches.len());
    assert!(seg.excluded.is_empty());
    check(&mesh, &seg, &opts).unwrap();
    // Re-centred seeds: the first patch is about a hemisphere, not a sliver.
    let biggest = seg.patches.iter().map(|p| p.area).fold(0.0, f64::max);
    assert!(biggest > 0.3 * mesh.area(), "{biggest} of {}", mesh.area());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, rng_seed: proptest::test_runner::RngSeed::Fixed(6), ..ProptestConfig::default() })]

    #[test]
    fn laws_hold_for_any_tolerance(tol_deg in 2.0f64..60.0, min_area_cm2 in 0.0f64..200.0,
                                    which in 0usize..6) {
        let kind = ShapeKind::ALL[which];
        let mesh = shape(kind, 1_500);
        let opts = SegmentOptions::default()
            .with_angle_tolerance(deg(tol_deg))
            .with_min_patch_area(min_area_cm2 * 1e-4);
        let (seg, _) = run(&mesh, &opts);
        prop_assert!(check(&mesh, &seg, &opts).is_ok(), "{kind}: {:?}", check(&mesh, &seg, &opts));
    }
}
