//! `rosi3d serve`: the local web app for an output folder (or a project, planned first).

use std::io::Write as _;
use std::net::IpAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};

/// Arguments of `rosi3d serve`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Open the printed address in a browser on this machine. The server answers only requests \
addressed to it by a loopback name (127.0.0.1, localhost, [::1]) and refuses foreign Host or \
Origin headers (DNS-rebinding protection). Stop it with Ctrl-C.

Examples:
  rosi3d demo && rosi3d serve out/demo
  rosi3d serve project.toml --out out/part   (plans the project first when OUT has no report)")]
pub struct ServeArgs {
    /// An output folder of `rosi3d demo`/`plan` (holding report.json), or a project file
    /// (.toml), which is planned into --out first unless that folder already holds a plan.
    #[arg(default_value = "out/demo")]
    pub path: PathBuf,
    /// Port to listen on (0: any free port).
    #[arg(long, default_value_t = rosi_web::DEFAULT_PORT)]
    pub port: u16,
    /// Address to listen on. Anything but loopback exposes the app to the network.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// Output folder for a project file (default: out/NAME, NAME being the file's stem).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Serve the front end from this folder (a `web/dist` build) instead of the one built in.
    #[arg(long, value_name = "DIR")]
    pub frontend_dir: Option<PathBuf>,
    /// Refuse changes: no planning and no saving from the page.
    #[arg(long)]
    pub read_only: bool,
    /// Largest workpiece file the page may upload (MiB).
    #[arg(long, value_name = "MIB", default_value_t = rosi_web::DEFAULT_MAX_UPLOAD_BYTES / (1024 * 1024))]
    pub max_upload_mb: usize,
}

fn is_project_file(p: &Path) -> bool {
    p.is_file()
        && p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// The folder to serve: `args.path` itself, or for a project file its output folder (planned
/// into when it has no report yet).
fn folder(args: &ServeArgs) -> anyhow::Result<PathBuf> {
    if !is_project_file(&args.path) {
        if args.out.is_some() {
            bail!(
                "--out only goes with a project file; {} is not one",
                args.path.display()
            );
        }
        return Ok(args.path.clone());
    }
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args
            .path
            .file_stem()
            .map_or_else(|| "project".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from("out").join(stem)
    });
    if out.join("report.json").is_file() {
        println!(
            "{} already holds a plan; serving it (plan again from the page)",
            out.display()
        );
        return Ok(out);
    }
    let project = rosi_io::project::load(&args.path)?;
    println!("planning {} into {}", args.path.display(), out.display());
    let mut progress = crate::progress::CliProgress::new();
    rosi_job::plan(&project, &out, &plan_options(), &mut progress)
        .with_context(|| format!("planning {}", args.path.display()))?;
    Ok(out)
}

fn plan_options() -> rosi_job::PlanOptions {
    rosi_job::PlanOptions {
        cad: rosi_cad::CadImportOptions {
            worker: crate::import::cad_worker(),
            ..Default::default()
        },
        ..Default::default()
    }
}

pub fn run_serve(args: &ServeArgs) -> anyhow::Result<ExitCode> {
    let root = folder(args)?;
    let frontend = match &args.frontend_dir {
        Some(d) => {
            if !d.join("index.html").is_file() {
                bail!(
                    "{}: no index.html (build the front end: cd web && npm ci && npm run build)",
                    d.display()
                );
            }
            rosi_web::Frontend::Dir(d.clone())
        }
        None => rosi_web::Frontend::Embedded,
    };
    let opts = rosi_web::ServeOptions {
        root: root.clone(),
        host: args.host,
        port: args.port,
        frontend,
        read_only: args.read_only,
        plan: plan_options(),
        max_upload_bytes: args.max_upload_mb.saturating_mul(1024 * 1024),
    };
    let server = rosi_web::Server::bind(&opts)?;
    if !args.host.is_loopback() {
        eprintln!(
            "warning: listening on {} — the app is reachable from the network",
            args.host
        );
    }
    if args.frontend_dir.is_none() && !rosi_web::FRONTEND_EMBEDDED {
        eprintln!(
            "note: this build has no front end built in (cd web && npm ci && npm run build, then \
             rebuild); the page says so and the API works"
        );
    }
    // Scripts read the `open URL` line and may close the pipe then: a server must not die of a
    // failed print, so errors are ignored here.
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "RoSi3D web app for {}", root.display());
    let _ = writeln!(out, "(Ctrl-C stops the server)");
    let _ = writeln!(out, "open {}", server.url());
    let _ = out.flush();
    drop(out);
    server.run()?;
    Ok(ExitCode::SUCCESS)
}
