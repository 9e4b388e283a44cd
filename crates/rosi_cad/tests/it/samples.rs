//! Every sample file imports: area, orientation, volume, components, placements.

use rosi_cad::{import_path, CadFormat, CadImport, SurfaceType};
use rosi_core::mesh::{Topology, TriMesh};
use rosi_core::CadFaceId;

use crate::util::{opts, sample};

struct Expect {
    file: &'static str,
    format: CadFormat,
    faces: usize,
    /// Closed-model volume in mm³ (README of the samples), `None` for open models.
    volume_mm3: Option<f64>,
    components: usize,
    solids: usize,
    /// Whether the model has creases or surface-type changes (the lens and the 45-face part are smooth B-splines, borders < 15°).
    creases: bool,
}

const SAMPLES: &[Expect] = &[
    Expect {
        file: "featuretype.STEP",
        format: CadFormat::Step,
        faces: 96,
        volume_mm3: Some(190_532.0),
        components: 1,
        solids: 1,
        creases: true,
    },
    Expect {
        file: "as1-oc-214.stp",
        format: CadFormat::Step,
        faces: 160,
        volume_mm3: Some(764_520.0),
        components: 18,
        solids: 18,
        creases: true,
    },
    Expect {
        file: "abc-0000.step",
        format: CadFormat::Step,
        faces: 25,
        volume_mm3: Some(3_166_280.0),
        components: 6,
        solids: 6,
        creases: true,
    },
    Expect {
        file: "ec_turbine-A.stp",
        format: CadFormat::Step,
        faces: 53,
        volume_mm3: None,
        components: 1,
        solids: 0,
        creases: true,
    },
    Expect {
        file: "sunglasses_lens.igs",
        format: CadFormat::Iges,
        faces: 9,
        volume_mm3: None,
        components: 1,
        solids: 0,
        creases: false,
    },
    Expect {
        file: "rounded_cube_igesio.igs",
        format: CadFormat::Iges,
        faces: 7,
        volume_mm3: Some(122_586.0),
        components: 1,
        solids: 1,
        creases: true,
    },
    Expect {
        file: "example_45_faces.iges",
        format: CadFormat::Iges,
        faces: 45,
        volume_mm3: None,
        components: 1,
        solids: 0,
        creases: false,
    },
    Expect {
        file: "OCC8842_cylinder_CATIA.igs",
        format: CadFormat::Iges,
        faces: 4,
        volume_mm3: Some(785_398.0),
        components: 1,
        solids: 1,
        creases: true,
    },
];

/// Vertex-connected components, computed independently of the crate.
fn components(mesh: &TriMesh) -> usize {
    let n = mesh.vertex_count();
    let mut label: Vec<usize> = (0..n).collect();
    // Propagate the smallest label until stable (small meshes; simple and independent).
    loop {
        let mut changed = false;
        for f in mesh.faces() {
            let m = f.iter().map(|v| label[v.idx()]).min().unwrap_or(0);
            for v in f {
                if label[v.idx()] != m {
                    label[v.idx()] = m;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut roots: Vec<usize> = mesh.faces().iter().map(|f| label[f[0].idx()]).collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

fn check(e: &Expect, cad: &CadImport) {
    let r = &cad.report;
    let m = &cad.mesh;
    assert_eq!(r.format, e.format, "{}", e.file);
    assert_eq!(r.cad_faces, e.faces, "{}: CAD faces", e.file);
    assert_eq!(r.solids, e.solids, "{}: solids", e.file);
    assert!(
        r.failures.is_empty(),
        "{}: failures {:?}",
        e.file,
        r.failures
    );
    assert_eq!(r.faces_by_surface_type.values().sum::<usize>(), e.faces);
    // Mesh area within 0.5 % of the B-rep area, measured on the mesh itself.
    let dev = m.area() / r.brep_area_m2 - 1.0;
    assert!(
        dev.abs() < 5e-3,
        "{}: area deviation {:.3} %",
        e.file,
        100.0 * dev
    );
    // Closed solids: outward and the right volume (m³ = 1e-9 mm³).
    if let Some(v) = e.volume_mm3 {
        let got = m.signed_volume() * 1e9;
        assert!(
            (got / v - 1.0).abs() < 0.01,
            "{}: volume {got:.0} mm³ vs {v:.0}",
            e.file
        );
    }
    // Closed solids mesh watertight and consistently wound: every edge is used exactly once in
    // each direction.
    if e.volume_mm3.is_some() {
        let topo = Topology::build(m);
        assert!(
            topo.boundary_edges().is_empty(),
            "{}: {} boundary edges",
            e.file,
            topo.boundary_edges().len()
        );
        assert!(
            topo.non_manifold_edges().is_empty(),
            "{}: non-manifold edges",
            e.file
        );
        let mut directed: Vec<(u32, u32)> = m
            .faces()
            .iter()
            .flat_map(|f| [(f[0].0, f[1].0), (f[1].0, f[2].0), (f[2].0, f[0].0)])
            .collect();
        directed.sort_unstable();
        let before = directed.len();
        directed.dedup();
        assert_eq!(
            directed.len(),
            before,
            "{}: an edge is used twice in the same direction",
            e.file
        );
    }
    // One connected component per connected B-rep shell (edge-connected, by rosi_core too).
    assert_eq!(
        Topology::build(m).components().1,
        e.components,
        "{}: topology components",
        e.file
    );
    assert_eq!(
        r.brep_components, e.components,
        "{}: B-rep components",
        e.file
    );
    assert_eq!(components(m), e.components, "{}: mesh components", e.file);
    assert_eq!(
        r.mesh_components, e.components,
        "{}: reported mesh components",
        e.file
    );
    // Per-triangle CAD face ids covering all faces; stored normals agree with the winding.
    let ids = m.cad_faces().expect("CAD face ids");
    assert_eq!(ids.len(), m.face_count());
    let mut seen = vec![false; r.cad_faces];
    ids.iter().for_each(|c| seen[c.idx()] = true);
    assert!(
        seen.iter().all(|&s| s),
        "{}: a face has no triangles",
        e.file
    );
    assert_eq!(r.face_surface_types.len(), r.cad_faces);
    assert!(r.welded_vertices > 0, "{}: nothing welded", e.file);
    assert_eq!(
        !m.feature_edges().is_empty(),
        e.creases,
        "{}: feature edges {}",
        e.file,
        m.feature_edges().len()
    );
    let normals = m.stored_vertex_normals().expect("normals");
    let agree = m
        .face_ids()
        .filter(|&f| {
            let n = m.face_normal_scaled(f);
            m.face(f)
                .iter()
                .map(|v| normals[v.idx()].dot(&n))
                .sum::<f64>()
                > 0.0
        })
        .count();
    assert!(
        agree as f64 > 0.98 * m.face_count() as f64,
        "{}: only {agree} of {} triangles agree with their vertex normals",
        e.file,
        m.face_count()
    );
}

#[test]
fn every_sample_imports() {
    let o = opts();
    for e in SAMPLES {
        let Some(path) = sample(e.file) else { return };
        let cad = import_path(&path, &o).unwrap_or_else(|err| panic!("{}: {err}", e.file));
        check(e, &cad);
    }
}

#[test]
fn featuretype_inch_units_become_metres() {
    let Some(path) = sample("featuretype.STEP") else {
        return;
    };
    let cad = import_path(&path, &opts()).expect("import");
    let bb = cad.mesh.bounding_box().expect("box");
    let mut ext = [
        bb.max.x - bb.min.x,
        bb.max.y - bb.min.y,
        bb.max.z - bb.min.z,
    ];
    ext.sort_by(f64::total_cmp);
    // 128 × 64 × 35 mm.
    for (got, want) in ext.iter().zip([0.035, 0.064, 0.128]) {
        assert!((got - want).abs() < 0.002, "extent {got} m vs {want} m");
    }
    let r = &cad.report;
    assert_eq!(r.faces_by_surface_type.get(&SurfaceType::Plane), Some(&49));
    assert_eq!(
        r.faces_by_surface_type.get(&SurfaceType::Cylinder),
        Some(&46)
    );
    assert_eq!(r.faces_by_surface_type.get(&SurfaceType::BSpline), Some(&1));
}

#[test]
fn as1_assembly_instances_are_placed() {
    let Some(path) = sample("as1-oc-214.stp") else {
        return;
    };
    let cad = import_path(&path, &opts()).expect("import");
    let m = &cad.mesh;
    let ids = m.cad_faces().expect("ids");
    // 18 placed solids: the per-component boxes must not all coincide (an importer that ignores
    // placements stacks the instances of each part on top of each other).
    let r = &cad.report;
    assert_eq!(r.solids, 18);
    assert_eq!(r.brep_components, 18);
    let mut centres: Vec<[i64; 3]> = Vec::new();
    let mut by_face: Vec<Vec<usize>> = vec![Vec::new(); r.cad_faces];
    for (t, c) in ids.iter().enumerate() {
        by_face[c.idx()].push(t);
    }
    for tris in by_face.iter().filter(|t| !t.is_empty()) {
        let c = m.face_centroid(rosi_core::FaceId::from_idx(tris[0]));
        centres.push([(c.x * 1e4) as i64, (c.y * 1e4) as i64, (c.z * 1e4) as i64]);
    }
    centres.sort_unstable();
    centres.dedup();
    assert!(
        centres.len() > 150,
        "instances overlap: {} distinct face positions",
        centres.len()
    );
    // The whole assembly spans ~264 mm diagonally, far more than any single part.
    assert!(
        (r.bbox_diagonal_m - 0.2637).abs() < 0.003,
        "diagonal {}",
        r.bbox_diagonal_m
    );
    let _ = CadFaceId(0);
}

#[test]
fn deflection_is_settable_and_relative_by_default() {
    let Some(path) = sample("OCC8842_cylinder_CATIA.igs") else {
        return;
    };
    let coarse = import_path(&path, &opts()).expect("import");
    let r = &coarse.report;
    assert!((r.linear_deflection_m / r.bbox_diagonal_m - 5e-4).abs() < 1e-9);
    let fine = import_path(
        &path,
        &rosi_cad::CadImportOptions {
            linear_deflection_m: Some(0.01e-3),
            angular_deflection_rad: 0.1,
            ..opts()
        },
    )
    .expect("import fine");
    assert!((fine.report.linear_deflection_m - 1e-5).abs() < 1e-12);
    assert!(fine.mesh.face_count() > 2 * coarse.mesh.face_count());
    let dev = fine.mesh.area() / fine.report.brep_area_m2 - 1.0;
    assert!(dev.abs() < 5e-4, "fine area deviation {dev}");
}

#[test]
fn reader_messages_are_surfaced() {
    let Some(path) = sample("ec_turbine-A.stp") else {
        return;
    };
    let cad = import_path(&path, &opts()).expect("import");
    let r = &cad.report;
    assert_eq!(r.load_fails, 7);
    let fail = r
        .messages
        .iter()
        .find(|m| m.severity == rosi_cad::Severity::Fail)
        .expect("a fail");
    assert!(
        fail.label.as_deref().is_some_and(|l| l.starts_with('#')),
        "{fail:?}"
    );
    assert!(cad
        .warnings
        .items()
        .iter()
        .any(|w| w.code == "occt-fail" && w.message.contains('#')));
    let json = serde_json::to_value(r).expect("json");
    assert_eq!(json["format"], "step");
    assert!(json["faces_by_surface_type"]["b_spline"]
        .as_u64()
        .is_some_and(|n| n == 31));
}
