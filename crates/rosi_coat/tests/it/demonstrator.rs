//! The demonstrator under a ring raster at the default task settings: coverage, CV, transfer
//! efficiency, drying; determinism.

use rosi_coat::demo::demonstrator_rings;
use rosi_coat::{
    coating_metrics, drying_metrics, paintable_faces, simulate, tune_raster, Dryer, MetricsOptions,
    RasterTuneOptions, Scene, SimulationOptions, SprayGun,
};
use rosi_shapes::{generate, ShapeKind, ShapeOptions};

#[test]
fn ring_raster_on_the_demonstrator() {
    let project = rosi_cell::Project::default();
    let (spray, dry) = (&project.tasks[0], &project.tasks[1]);
    let mesh = generate(
        ShapeKind::Demonstrator,
        &ShapeOptions::default().with_target_triangles(5000),
    );
    let gun = SprayGun::for_task(spray);
    let dryer = Dryer::for_task(dry);
    let opts = SimulationOptions {
        sample_fraction: 0.5,
        ..SimulationOptions::default()
    };
    let scene = Scene::new(&mesh, gun.footprint.scale(), &opts);
    let tuning = tune_raster(
        &gun.footprint,
        spray.stroke_spacing(),
        &RasterTuneOptions::default(),
    )
    .unwrap();
    let traj = demonstrator_rings(
        spray.stroke_spacing(),
        spray.standoff,
        spray.speed,
        tuning.end_extension,
        96,
        0.0,
    );
    let field = simulate(&scene, &gun.source(), &[&traj], &opts).unwrap();
    let paintable = paintable_faces(&mesh, 0.5);
    let target = gun.nominal_film(spray.speed, spray.stroke_spacing());
    let m = coating_metrics(
        &mesh,
        &scene.samples,
        &field,
        &paintable,
        gun.solids_rate() * field.on_time,
        &MetricsOptions {
            target: Some(target),
            ..MetricsOptions::default()
        },
    );
    eprintln!(
        "demonstrator rings: coverage {:.2} %, mean {:.1} µm, CV {:.1} %, p5 {:.1} µm, p95 {:.1} µm, min {:.1} µm, TE {:.1} %, under-coated {} regions {:.1} cm²",
        100.0 * m.film.coverage,
        m.film.mean * 1e6,
        100.0 * m.film.cv,
        m.film.p5 * 1e6,
        m.film.p95 * 1e6,
        m.film.min * 1e6,
        100.0 * m.transfer_efficiency,
        m.under_coated_count,
        m.under_coated_area * 1e4
    );
    // This simple ring raster leaves the rounded top edge of the rim thin (about 60 % of the
    // target) and over-paints the concave foot of the dome (about 150 %): coverage 97.4 %,
    // CV 25.3 % at 5000 triangles. Real paths come from the coverage planner.
    assert!(m.film.coverage > 0.95, "{m:?}");
    assert!(m.film.cv < 0.30, "{m:?}");
    assert!(
        m.transfer_efficiency > 0.2 && m.transfer_efficiency < 0.65,
        "{m:?}"
    );
    assert!((m.film.mean / target - 1.0).abs() < 0.5);

    // The dryer follows the same rings only over the top half of the profile: the rim is
    // sprayed but not dried.
    let dry_traj = demonstrator_rings(dry.stroke_spacing(), dry.standoff, dry.speed, 0.1, 96, 0.0);
    let mut half = dry_traj.clone();
    half.samples.retain(|s| s.tcp.z > 0.1);
    let dscene = Scene::new(&mesh, gun.footprint.scale(), &opts);
    let full = simulate(&dscene, &dryer.source(), &[&dry_traj], &opts).unwrap();
    let part = simulate(&dscene, &dryer.source(), &[&half], &opts).unwrap();
    let fv = field.face_values(&scene.samples);
    let dm = MetricsOptions::default();
    let d_full = drying_metrics(
        &mesh,
        &dscene.samples,
        &full,
        &fv,
        m.film.threshold,
        &paintable,
        &dm,
    );
    let d_half = drying_metrics(
        &mesh,
        &dscene.samples,
        &part,
        &fv,
        m.film.threshold,
        &paintable,
        &dm,
    );
    eprintln!(
        "drying: full {:.2} % dried, half {:.2} % dried, {:.1} cm² sprayed but not dried",
        100.0 * d_full.dried_fraction_of_sprayed,
        100.0 * d_half.dried_fraction_of_sprayed,
        d_half.sprayed_not_dried_area * 1e4
    );
    assert!(
        d_full.dried_fraction_of_sprayed > d_half.dried_fraction_of_sprayed + 0.1,
        "{d_full:?}"
    );
    assert!(d_half.sprayed_not_dried_count >= 1 && d_half.sprayed_not_dried_area > 0.01);
    let biggest = &d_half.sprayed_not_dried[0];
    assert!(biggest.centroid[2] < 0.035, "the rim: {biggest:?}");
    assert!(biggest.area > 0.02, "the rim: {biggest:?}");

    // Deterministic.
    let again = simulate(&scene, &gun.source(), &[&traj], &opts).unwrap();
    assert_eq!(again.values, field.values);
}

#[test]
fn cell_stage_reports_both_tasks() {
    use rosi_coat::{simulate_cell, CellCoatingOptions};
    let project = rosi_cell::Project::default();
    let (spray, dry) = (&project.tasks[0], &project.tasks[1]);
    let mesh = generate(
        ShapeKind::Demonstrator,
        &ShapeOptions::default().with_target_triangles(2000),
    );
    let mut t1 = demonstrator_rings(
        spray.stroke_spacing(),
        spray.standoff,
        spray.speed,
        0.05,
        64,
        0.0,
    );
    t1.task = spray.task.clone();
    let mut t2 = demonstrator_rings(dry.stroke_spacing(), dry.standoff, dry.speed, 0.1, 64, 0.0);
    t2.task = dry.task.clone();
    let opts = CellCoatingOptions {
        simulation: SimulationOptions {
            sample_fraction: 1.0,
            ..SimulationOptions::default()
        },
        ..CellCoatingOptions::default()
    };
    let c = simulate_cell(&project, &mesh, &[t2.clone(), t1.clone()], &opts).unwrap();
    assert_eq!(c.tasks.len(), 2);
    assert_eq!(c.tasks[0].task, "T_ROB1");
    let f = c.figures();
    let film = f[0].film.as_ref().unwrap();
    assert!((film.target_um - 52.0).abs() < 0.01, "{film:?}");
    assert!(film.coverage_percent > 90.0 && film.cv_percent > 0.0);
    let raster = film.raster.as_ref().unwrap();
    // The layout the model would feed into the paths: the optimised spacing and the end
    // extension of the raster figures.
    let layout = rosi_coat::stroke_layout(spray);
    assert!((layout.spacing - 0.0515).abs() < 0.0005, "{layout:?}");
    assert!((layout.end_extension * 1e3 - raster.end_extension_mm).abs() < 1e-3);
    assert!(raster.optimised_cv_percent < raster.plain_cv_percent);
    assert!(f[1].drying.as_ref().unwrap().dried_percent_of_sprayed > 50.0);
    let faces = c.film_faces_um();
    assert_eq!(faces.len(), mesh.face_count());
    assert!(
        faces.iter().any(|v| v.is_nan()),
        "the bottom is not paintable"
    );
    let (v, a) = c.film_samples_um();
    assert_eq!(v.len(), a.len());
    // Same input, same figures.
    let again = simulate_cell(&project, &mesh, &[t1, t2], &opts).unwrap();
    assert_eq!(again.figures(), f);
}
