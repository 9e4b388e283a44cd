//! `rosi3d import FILE -o OUT.(ply|stl|obj)`: STEP/IGES → triangle mesh through rosi_cad.
//!
//! The same verb hosts the CAD worker process (`rosi3d import --rosi-cad-worker …`, hidden), so
//! the `rosi3d` binary needs no separate `rosi3d-cad-worker` next to it.
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use rosi_cad::{CadImportOptions, CadImportReport, WorkerCommand};
use rosi_core::units::{deg, mm, to_deg, to_mm};

/// Arguments of `rosi3d import`.
#[derive(Debug, clap::Args)]
pub struct ImportArgs {
    /// The STEP (.step, .stp) or IGES (.iges, .igs) file.
    #[arg(required_unless_present = "rosi_cad_worker")]
    pub file: Option<PathBuf>,
    /// The mesh to write: .ply, .stl or .obj (millimetres).
    #[arg(
        short,
        long,
        value_name = "OUT",
        required_unless_present = "rosi_cad_worker"
    )]
    pub output: Option<PathBuf>,
    /// Linear (chordal) deflection in mm [default: 0.05 % of the part's bounding-box diagonal].
    #[arg(long, value_name = "MM")]
    pub linear_deflection: Option<f64>,
    /// Angular deflection in degrees [default: 20].
    #[arg(long, value_name = "DEG")]
    pub angular_deflection: Option<f64>,
    /// Mark CAD face borders sharper than this as feature edges, in degrees [default: 25].
    #[arg(long, value_name = "DEG")]
    pub feature_angle: Option<f64>,
    /// Keep the rest of the model when some faces fail to mesh (they are listed).
    #[arg(long)]
    pub allow_partial: bool,
    /// Time limit for reading and meshing, in seconds.
    #[arg(long, value_name = "S", default_value_t = 120.0)]
    pub timeout: f64,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Internal: run as the CAD worker process (INPUT OUTPUT key=value…).
    #[arg(long, hide = true, num_args = 2.., allow_hyphen_values = true, value_name = "ARG")]
    pub rosi_cad_worker: Option<Vec<OsString>>,
}

/// The worker for CAD imports started by this binary (`import`, and `plan`/`demo` when they read
/// STEP/IGES): `ROSI3D_CAD_WORKER` if set (`None` = let rosi_cad find it), else this very
/// executable through the hidden `import --rosi-cad-worker` entry.
pub fn cad_worker() -> Option<WorkerCommand> {
    if std::env::var_os(rosi_cad::WORKER_ENV).is_some() {
        return None;
    }
    let exe = std::env::current_exe().ok()?;
    Some(WorkerCommand::new(exe).with_args(["import", "--rosi-cad-worker"]))
}

fn options(args: &ImportArgs) -> anyhow::Result<CadImportOptions> {
    let mut o = CadImportOptions {
        worker: cad_worker(),
        allow_partial: args.allow_partial,
        ..Default::default()
    };
    if let Some(v) = args.linear_deflection {
        anyhow::ensure!(
            v.is_finite() && v > 0.0,
            "--linear-deflection must be > 0 mm, got {v}"
        );
        o.linear_deflection_m = Some(mm(v));
    }
    if let Some(v) = args.angular_deflection {
        anyhow::ensure!(
            v.is_finite() && v > 0.0,
            "--angular-deflection must be > 0°, got {v}"
        );
        o.angular_deflection_rad = deg(v);
    }
    if let Some(v) = args.feature_angle {
        anyhow::ensure!(
            v.is_finite() && v >= 0.0,
            "--feature-angle must be ≥ 0°, got {v}"
        );
        o.feature_angle_rad = deg(v);
    }
    anyhow::ensure!(
        args.timeout.is_finite() && args.timeout > 0.0,
        "--timeout must be > 0 s, got {}",
        args.timeout
    );
    o.timeout = Duration::from_secs_f64(args.timeout);
    Ok(o)
}

fn print_report(r: &CadImportReport, out: &std::path::Path) {
    let types: Vec<String> = r
        .faces_by_surface_type
        .iter()
        .map(|(t, n)| format!("{t:?} {n}"))
        .collect();
    println!(
        "read {} ({} roots): {} CAD faces ({}), {} solids ({} from sewing), {} shells ({} closed), {} free faces",
        r.format,
        r.roots,
        r.cad_faces,
        types.join(", "),
        r.solids,
        r.sewn_solids,
        r.shells,
        r.closed_shells,
        r.free_faces
    );
    println!(
        "mesh: {} triangles, {} vertices ({} welded), {} components, {} feature edges",
        r.triangles, r.vertices, r.welded_vertices, r.mesh_components, r.feature_edges
    );
    println!(
        "area: B-rep {:.1} mm², mesh {:.1} mm² ({:+.3} %); volume: B-rep {:.1} mm³, mesh {:.1} mm³",
        r.brep_area_m2 * 1e6,
        r.mesh_area_m2 * 1e6,
        100.0 * r.area_deviation,
        r.brep_volume_m3 * 1e9,
        r.mesh_volume_m3 * 1e9
    );
    println!(
        "deflection {:.4} mm, {:.1}°; sewing tolerance {:.4} mm; reader: {} load fails, {} load warnings, {} transfer fails, {} transfer warnings",
        to_mm(r.linear_deflection_m),
        to_deg(r.angular_deflection_rad),
        to_mm(r.sewing_tolerance_m),
        r.load_fails,
        r.load_warnings,
        r.transfer_fails,
        r.transfer_warnings
    );
    if !r.failures.is_empty() {
        let ids: Vec<String> = r.failures.iter().map(|f| f.face.to_string()).collect();
        println!("faces that failed to mesh (left out): {}", ids.join(", "));
    }
    let t = &r.times;
    println!(
        "time: read {:.3} s, transfer {:.3} s, heal {:.3} s, mesh {:.3} s, extract {:.3} s, features {:.3} s, weld {:.3} s; total {:.3} s",
        t.read_s, t.transfer_s, t.heal_s, t.mesh_s, t.extract_s, t.features_s, t.weld_s, t.total_s
    );
    println!("wrote {}", out.display());
}

/// Run `rosi3d import`.
pub fn run_import(args: &ImportArgs) -> anyhow::Result<ExitCode> {
    if let Some(worker_args) = &args.rosi_cad_worker {
        let code = rosi_cad::run_worker(worker_args);
        return Ok(ExitCode::from(u8::try_from(code).unwrap_or(1)));
    }
    let (Some(file), Some(out)) = (&args.file, &args.output) else {
        anyhow::bail!("usage: rosi3d import FILE -o OUT.(ply|stl|obj)");
    };
    anyhow::ensure!(
        rosi_io::mesh::MeshFormat::from_path(out).is_some(),
        "the output must end in .ply, .stl or .obj: {}",
        out.display()
    );
    let opts = options(args)?;
    let cad = rosi_cad::import_path(file, &opts)?;
    let wopts = rosi_io::mesh::WriteOptions {
        normals: true,
        ..Default::default()
    };
    rosi_io::mesh::write_mesh_path(out, &cad.mesh, &wopts)
        .with_context(|| format!("cannot write the mesh: {}", out.display()))?;
    if args.json {
        let v = serde_json::json!({
            "input": file,
            "output": out,
            "report": cad.report,
            "warnings": cad.warnings.items(),
        });
        println!("{v}");
    } else {
        for w in cad.warnings.items() {
            eprintln!("warning [{}]: {}", w.code, w.message);
        }
        print_report(&cad.report, out);
    }
    Ok(ExitCode::SUCCESS)
}
