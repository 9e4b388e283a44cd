//! The worker side: run OpenCASCADE on one file and write the result for the parent.
//!
//! Protocol: `worker [prefix…] INPUT OUTPUT key=value…`; exit code 0 once OUTPUT holds a
//! result (which may itself carry an OpenCASCADE error), 2 for bad arguments, 3 when OUTPUT
//! cannot be written. Anything else (a signal, another code) is a crash.

use std::ffi::OsString;
use std::io::Write;
use std::path::PathBuf;

use crate::ffi::{self, OcctOptions};
use crate::report::CadFormat;

/// Exit code: bad arguments.
pub(crate) const EXIT_USAGE: i32 = 2;
/// Exit code: the result file cannot be written.
pub(crate) const EXIT_WRITE: i32 = 3;

/// The `key=value` arguments of the worker protocol.
pub(crate) fn encode_options(format: CadFormat, o: &OcctOptions) -> Vec<String> {
    let fmt = match format {
        CadFormat::Step => "step",
        CadFormat::Iges => "iges",
    };
    vec![
        format!("format={fmt}"),
        format!("linear_deflection_mm={}", o.linear_deflection_mm),
        format!(
            "relative_linear_deflection={}",
            o.relative_linear_deflection
        ),
        format!("angular_deflection_rad={}", o.angular_deflection_rad),
        format!("sewing_tolerance_mm={}", o.sewing_tolerance_mm),
        format!("relative_sewing_tolerance={}", o.relative_sewing_tolerance),
        format!("sew={}", o.sew),
        format!("parallel={}", o.parallel),
    ]
}

fn parse_options(kvs: &[OsString]) -> Result<OcctOptions, String> {
    let mut o = OcctOptions::default();
    for kv in kvs {
        let kv = kv
            .to_str()
            .ok_or_else(|| format!("argument {kv:?} is not UTF-8"))?;
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| format!("argument {kv:?} is not key=value"))?;
        let f = || v.parse::<f64>().map_err(|e| format!("{k}: {e}"));
        let i = || v.parse::<i32>().map_err(|e| format!("{k}: {e}"));
        match k {
            "format" => {
                o.format = match v {
                    "step" => ffi::STEP,
                    "iges" => ffi::IGES,
                    _ => return Err(format!("unknown format {v:?}")),
                }
            }
            "linear_deflection_mm" => o.linear_deflection_mm = f()?,
            "relative_linear_deflection" => o.relative_linear_deflection = f()?,
            "angular_deflection_rad" => o.angular_deflection_rad = f()?,
            "sewing_tolerance_mm" => o.sewing_tolerance_mm = f()?,
            "relative_sewing_tolerance" => o.relative_sewing_tolerance = f()?,
            "sew" => o.sew = i()?,
            "parallel" => o.parallel = i()?,
            _ => return Err(format!("unknown option {k:?}")),
        }
    }
    if o.format == 0 {
        return Err("format=step|iges is required".into());
    }
    Ok(o)
}

/// Run the worker on its arguments (without the program name and any prefix): `INPUT OUTPUT
/// key=value…`. Returns the process exit code. Embed it in a program (e.g. behind a hidden
/// sub-command) and point [`crate::WorkerCommand`] at that program to avoid shipping the
/// separate `rosi3d-cad-worker` binary.
#[must_use]
#[expect(
    clippy::print_stderr,
    reason = "the worker explains usage errors to its parent on stderr"
)]
pub fn run_worker(args: &[OsString]) -> i32 {
    let [input, output, kvs @ ..] = args else {
        eprintln!("usage: rosi3d-cad-worker INPUT OUTPUT key=value…");
        return EXIT_USAGE;
    };
    let opts = match parse_options(kvs) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("rosi3d-cad-worker: {e}");
            return EXIT_USAGE;
        }
    };
    let Some(input) = input.to_str() else {
        eprintln!("rosi3d-cad-worker: the input path is not UTF-8");
        return EXIT_USAGE;
    };
    ffi::worker_init();
    let out = ffi::import(input, &opts);
    let bytes = crate::wire::encode(&out);
    let output = PathBuf::from(output);
    let written = std::fs::File::create(&output).and_then(|mut f| {
        f.write_all(&bytes)?;
        f.sync_all()
    });
    match written {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("rosi3d-cad-worker: cannot write {}: {e}", output.display());
            EXIT_WRITE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_round_trip() {
        let o = OcctOptions {
            format: ffi::IGES,
            linear_deflection_mm: 0.1,
            relative_linear_deflection: 5e-4,
            angular_deflection_rad: 0.35,
            sewing_tolerance_mm: 0.0,
            relative_sewing_tolerance: 1e-4,
            sew: 1,
            parallel: 0,
        };
        let args: Vec<OsString> = encode_options(CadFormat::Iges, &o)
            .into_iter()
            .map(OsString::from)
            .collect();
        let back = parse_options(&args).expect("parse");
        assert_eq!(format!("{back:?}"), format!("{o:?}"));
    }

    #[test]
    fn bad_options() {
        assert!(parse_options(&[OsString::from("format=dxf")]).is_err());
        assert!(parse_options(&[OsString::from("format=step"), OsString::from("sew")]).is_err());
        assert!(parse_options(&[]).is_err());
        assert_eq!(run_worker(&[OsString::from("only-one")]), EXIT_USAGE);
    }
}
