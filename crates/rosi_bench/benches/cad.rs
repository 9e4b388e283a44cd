//! CAD import per sample file of `shared/data/cad`: read + transfer + heal + triangulate (in the
//! worker process, through OpenCASCADE) + weld + feature edges — all of `rosi_cad::import_path`,
//! including starting the worker. The bench binary is its own worker (`--rosi-cad-worker`).
//! Prints the phase times of one import per file too.
#![expect(missing_docs, reason = "a bench binary")]
#![expect(clippy::print_stderr, reason = "the bench prints phase times")]

use std::ffi::OsString;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, Criterion};
use rosi_cad::{import_path, CadImportOptions, WorkerCommand};

const CAD_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/cad");

const FILES: &[&str] = &[
    "featuretype.STEP",
    "as1-oc-214.stp",
    "abc-0000.step",
    "ec_turbine-A.stp",
    "sunglasses_lens.igs",
    "rounded_cube_igesio.igs",
    "example_45_faces.iges",
    "OCC8842_cylinder_CATIA.igs",
];

fn cad(c: &mut Criterion) {
    let Ok(exe) = std::env::current_exe() else {
        return;
    };
    let opts = CadImportOptions {
        worker: Some(WorkerCommand::new(exe).with_args(["--rosi-cad-worker"])),
        ..CadImportOptions::default()
    };
    let mut g = c.benchmark_group("cad_import");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for name in FILES {
        let path = PathBuf::from(CAD_DIR).join(name);
        if !path.is_file() {
            eprintln!("skipped: {} not found", path.display());
            continue;
        }
        let r = import_path(&path, &opts).expect("import").report;
        let t = &r.times;
        eprintln!(
            "{name}: {} faces, {} triangles; read {:.1} ms, transfer {:.1} ms, heal {:.1} ms, mesh {:.1} ms, \
             extract {:.1} ms, worker {:.1} ms, features {:.1} ms, weld {:.1} ms, total {:.1} ms",
            r.cad_faces,
            r.triangles,
            1e3 * t.read_s,
            1e3 * t.transfer_s,
            1e3 * t.heal_s,
            1e3 * t.mesh_s,
            1e3 * t.extract_s,
            1e3 * t.worker_s,
            1e3 * t.features_s,
            1e3 * t.weld_s,
            1e3 * t.total_s
        );
        g.bench_function(*name, |b| {
            b.iter(|| black_box(import_path(&path, &opts).expect("import")));
        });
    }
    g.finish();
}

criterion_group!(benches, cad);

fn main() {
    let args: Vec<OsString> = std::env::args_os().collect();
    if args.get(1).is_some_and(|a| a == "--rosi-cad-worker") {
        std::process::exit(rosi_cad::run_worker(&args[2..]));
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
