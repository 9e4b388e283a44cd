//! Running the worker process with a time limit.

use std::ffi::OsString;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use crate::error::CadError;
use crate::ffi::OcctOutput;
use crate::options::WorkerCommand;

/// The worker binary's file name.
pub const WORKER_NAME: &str = "rosi3d-cad-worker";

/// The environment variable that names the worker executable.
pub const WORKER_ENV: &str = "ROSI3D_CAD_WORKER";

/// Where the worker is: `ROSI3D_CAD_WORKER`, else `rosi3d-cad-worker` next to the current
/// executable, else in its parent folder (cargo's test binaries live in `target/*/deps`).
///
/// # Errors
/// [`CadError::WorkerNotFound`] listing the places looked at.
pub fn find_worker() -> Result<WorkerCommand, CadError> {
    if let Some(p) = std::env::var_os(WORKER_ENV) {
        return Ok(WorkerCommand::new(p));
    }
    let mut searched = Vec::new();
    if let Ok(exe) = std::env::current_exe() {
        let name = format!("{WORKER_NAME}{}", std::env::consts::EXE_SUFFIX);
        let mut dir = exe.parent();
        for _ in 0..2 {
            let Some(d) = dir else { break };
            let cand = d.join(&name);
            if cand.is_file() {
                return Ok(WorkerCommand::new(cand));
            }
            searched.push(cand);
            dir = d.parent();
        }
    }
    Err(CadError::WorkerNotFound { searched })
}

fn describe(status: ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            let name = match sig {
                4 => " (SIGILL)",
                6 => " (SIGABRT)",
                7 => " (SIGBUS)",
                8 => " (SIGFPE)",
                9 => " (SIGKILL)",
                11 => " (SIGSEGV, segmentation fault)",
                _ => "",
            };
            return format!("killed by signal {sig}{name}");
        }
    }
    match status.code() {
        Some(c) => format!("exit code {c}"),
        None => "unknown exit status".into(),
    }
}

fn tail(path: &Path, max: usize) -> String {
    let mut s = String::new();
    if let Ok(mut f) = File::open(path) {
        let mut b = Vec::new();
        if f.read_to_end(&mut b).is_ok() {
            let start = b.len().saturating_sub(max);
            s = String::from_utf8_lossy(&b[start..]).trim().to_owned();
        }
    }
    s
}

/// Run the worker on `input` and decode its answer. Kills it after `timeout`.
pub(crate) fn run(
    worker: &WorkerCommand,
    input: &Path,
    kvs: &[String],
    timeout: Duration,
) -> Result<(OcctOutput, f64), CadError> {
    let internal = |message: String| CadError::Internal {
        path: input.to_path_buf(),
        message,
    };
    let dir = tempfile::Builder::new()
        .prefix("rosi3d-cad-")
        .tempdir()
        .map_err(|e| internal(format!("cannot create a temporary folder: {e}")))?;
    let out = dir.path().join("result.bin");
    let stdout_path = dir.path().join("stdout.txt");
    let stderr_path = dir.path().join("stderr.txt");
    let open = |p: &PathBuf| {
        File::create(p).map_err(|e| internal(format!("cannot create {}: {e}", p.display())))
    };
    let (so, se) = (open(&stdout_path)?, open(&stderr_path)?);
    let t0 = Instant::now();
    let mut child = Command::new(&worker.program)
        .args(&worker.args)
        .arg(input)
        .arg(&out)
        .args(kvs.iter().map(OsString::from))
        .stdin(Stdio::null())
        .stdout(Stdio::from(so))
        .stderr(Stdio::from(se))
        .spawn()
        .map_err(|source| CadError::WorkerSpawn {
            program: worker.program.clone(),
            source,
        })?;

    let mut nap = Duration::from_millis(2);
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) => {}
            Err(e) => return Err(internal(format!("cannot wait for the worker: {e}"))),
        }
        if t0.elapsed() >= timeout {
            // Best effort: the child may have exited in between.
            let _ = child.kill();
            let _ = child.wait();
            return Err(CadError::TimedOut {
                path: input.to_path_buf(),
                timeout,
            });
        }
        std::thread::sleep(nap.min(timeout.saturating_sub(t0.elapsed())));
        nap = (nap * 2).min(Duration::from_millis(25));
    };
    let worker_s = t0.elapsed().as_secs_f64();
    if !status.success() {
        let err = tail(&stderr_path, 600);
        return Err(CadError::Crashed {
            path: input.to_path_buf(),
            status: describe(status),
            stderr: if err.is_empty() {
                String::new()
            } else {
                format!("; stderr: {err}")
            },
        });
    }
    let bytes = std::fs::read(&out).map_err(|e| CadError::Crashed {
        path: input.to_path_buf(),
        status: format!("exited without a result ({e})"),
        stderr: String::new(),
    })?;
    let decoded =
        crate::wire::decode(&bytes).map_err(|e| internal(format!("worker result: {e}")))?;
    Ok((decoded, worker_s))
}
