//! Names, parsing, options, determinism and triangle counts.

use rosi_shapes::{generate, ShapeError, ShapeKind, ShapeOptions};

use crate::shape;

#[test]
fn names_round_trip() {
    let names: Vec<&str> = ShapeKind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(
        names,
        [
            "demonstrator",
            "cube",
            "torus",
            "hood",
            "bowl",
            "plate-holes",
            "blade"
        ]
    );
    for k in ShapeKind::ALL {
        assert_eq!(k.name().parse::<ShapeKind>(), Ok(k));
        assert_eq!(k.to_string(), k.name());
        assert!(!k.description().is_empty());
        let json = serde_json::to_string(&k).expect("serialises");
        assert_eq!(json, format!("\"{}\"", k.name()));
    }
    assert_eq!(
        "Plate_Holes".parse::<ShapeKind>(),
        Ok(ShapeKind::PlateHoles)
    );
    assert!(
        matches!("ufo".parse::<ShapeKind>(), Err(ShapeError::UnknownShape { name }) if name == "ufo")
    );
}

#[test]
fn options_default_and_builder() {
    assert_eq!(ShapeOptions::default().target_triangles, 20_000);
    assert_eq!(
        ShapeOptions::default()
            .with_target_triangles(7)
            .target_triangles,
        7
    );
}

#[test]
fn triangle_counts_are_within_a_quarter_of_the_target() {
    for kind in ShapeKind::ALL {
        for t in [500, 800, 1_500, 3_000, 10_000, 33_333, 100_000, 400_000] {
            let n = shape(kind, t).face_count();
            let ratio = n as f64 / t as f64;
            // Promised: ±25 %; measured at worst 9 % (the demonstrator near 1000).
            assert!(
                (0.88..=1.12).contains(&ratio),
                "{kind}: {n} triangles for target {t}"
            );
        }
    }
}

#[test]
fn two_million_triangles() {
    for kind in ShapeKind::ALL {
        let n = shape(kind, 2_000_000).face_count();
        assert!(n.abs_diff(2_000_000) < 500_000, "{kind}: {n}");
    }
}

#[test]
fn tiny_targets_give_the_coarsest_mesh() {
    for kind in ShapeKind::ALL {
        for t in [0, 1, 10] {
            let m = shape(kind, t);
            let coarse = shape(kind, 500).face_count();
            assert!(
                m.face_count() > 0 && m.face_count() <= coarse,
                "{kind} at {t}: {} (at 500: {coarse})",
                m.face_count()
            );
            assert!(
                !kind.is_closed() || m.signed_volume() > 0.0,
                "{kind} at {t}"
            );
        }
    }
}

#[test]
fn generation_is_deterministic() {
    for kind in ShapeKind::ALL {
        let opts = ShapeOptions::default().with_target_triangles(4_000);
        let a = generate(kind, &opts);
        let b = generate(kind, &opts);
        assert_eq!(a, b, "{kind}");
        let bits = |m: &rosi_core::mesh::TriMesh| -> Vec<u64> {
            m.positions()
                .iter()
                .flat_map(|p| [p.x, p.y, p.z].map(f64::to_bits))
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{kind}");
    }
}

mod props {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};
    use rosi_shapes::ShapeKind;

    use crate::shape;

    proptest! {
        #![proptest_config(Config {
            cases: 48,
            rng_seed: RngSeed::Fixed(0x5A_0E5),
            failure_persistence: None,
            ..Config::default()
        })]

        /// Any target in range: count within ±25 %, closed shapes closed with positive volume.
        #[test]
        fn any_target_is_honoured(k in 0..ShapeKind::ALL.len(), t in 500usize..60_000) {
            let kind = ShapeKind::ALL[k];
            let m = shape(kind, t);
            let n = m.face_count();
            prop_assert!(n.abs_diff(t) * 4 <= t, "{} {} -> {}", kind, t, n);
            let mut edges: Vec<(u32, u32)> = m
                .faces()
                .iter()
                .flat_map(|f| (0..3).map(move |i| (f[i].0, f[(i + 1) % 3].0)))
                .collect();
            edges.sort_unstable();
            // Each directed edge once (consistent orientation, manifold) ...
            prop_assert!(edges.windows(2).all(|w| w[0] != w[1]));
            if kind.is_closed() {
                // ... and its twin present (watertight).
                prop_assert!(edges.iter().all(|&(u, v)| edges.binary_search(&(v, u)).is_ok()));
                prop_assert!(m.signed_volume() > 0.0);
            }
        }
    }
}
