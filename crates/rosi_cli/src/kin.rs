//! `rosi3d fk` and `rosi3d ik`: forward and inverse kinematics at the command line.
//!
//! Millimetres and degrees here; quaternions in ABB order `[q1, q2, q3, q4] = [w, x, y, z]`,
//! printed with `q1 >= 0`. Everything inside `rosi_robot` is SI.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context};
use rosi_core::math::{pose_from_wxyz, quat_to_wxyz, Point3, Pose};
use rosi_core::units::{mm, to_mm};
use rosi_robot::{IkError, IkOptions, IkSolution, Joints, RobotModel, RobotModelId};
use serde_json::{json, Value};

/// Arguments of `rosi3d fk`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Joints are ABB controller angles (for the IRB 2400/4400 axis 3 is \
    measured against the base, as on the controller). Exit codes: 0 success, 2 bad input."
)]
pub struct FkArgs {
    /// Robot model: IRB2400_16, IRB4400_60, IRB6620 (or irb2400, irb4400, irb6620).
    #[arg(long, value_name = "MODEL")]
    pub robot: String,
    /// ABB controller joint angles j1,j2,j3,j4,j5,j6 in degrees.
    #[arg(
        long,
        value_name = "J1,..,J6",
        allow_hyphen_values = true,
        required_unless_present = "csv",
        conflicts_with = "csv"
    )]
    pub joints: Option<String>,
    /// TCP in the tool0 (flange) frame: x,y,z,q1,q2,q3,q4 (mm; quaternion w,x,y,z). Without it
    /// the pose of tool0 is printed.
    #[arg(long, value_name = "X,Y,Z,Q1,Q2,Q3,Q4", allow_hyphen_values = true)]
    pub tool: Option<String>,
    /// Read joint vectors from a CSV file with the header j1,j2,j3,j4,j5,j6 (degrees).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print JSON (one object per input line with --csv).
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rosi3d ik`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Exit codes: 0 every pose has a solution, 1 some pose is unreachable \
    (the reason is printed: out_of_reach, joint_limit or coupled_limit), 2 bad input.\n\
    Solutions are ABB controller angles in degrees, ordered by cfx, then ascending A1..A6."
)]
pub struct IkArgs {
    /// Robot model: IRB2400_16, IRB4400_60, IRB6620 (or irb2400, irb4400, irb6620).
    #[arg(long, value_name = "MODEL")]
    pub robot: String,
    /// TCP pose in the robot base frame: x,y,z,q1,q2,q3,q4 (mm; quaternion w,x,y,z).
    #[arg(
        long,
        value_name = "X,Y,Z,Q1,Q2,Q3,Q4",
        allow_hyphen_values = true,
        required_unless_present = "csv",
        conflicts_with = "csv"
    )]
    pub pose: Option<String>,
    /// TCP in the tool0 (flange) frame: x,y,z,q1,q2,q3,q4 (mm; quaternion w,x,y,z). Without it
    /// the pose is that of tool0.
    #[arg(long, value_name = "X,Y,Z,Q1,Q2,Q3,Q4", allow_hyphen_values = true)]
    pub tool: Option<String>,
    /// Read poses from a CSV file with the header x,y,z,q1,q2,q3,q4 (mm).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print JSON (one object per input line with --csv).
    #[arg(long)]
    pub json: bool,
}

const JOINT_COLUMNS: [&str; 6] = ["j1", "j2", "j3", "j4", "j5", "j6"];
const POSE_COLUMNS: [&str; 7] = ["x", "y", "z", "q1", "q2", "q3", "q4"];

/// Run `rosi3d fk`.
///
/// # Errors
/// Bad input: unknown model, unparseable or missing numbers, a bad CSV file or line.
pub fn run_fk(args: &FkArgs) -> anyhow::Result<ExitCode> {
    quiet_broken_pipe(fk(args))
}

fn fk(args: &FkArgs) -> anyhow::Result<ExitCode> {
    let model = parse_model(&args.robot)?;
    let tool = args
        .tool
        .as_deref()
        .map(|t| parse_pose(t).context("--tool"))
        .transpose()?;
    let inputs: Vec<(Option<usize>, [f64; 6])> = match (&args.joints, &args.csv) {
        (Some(j), None) => vec![(None, parse_numbers::<6>(j).context("--joints")?)],
        (None, Some(path)) => read_csv(path, &JOINT_COLUMNS)?
            .into_iter()
            .map(|(l, v)| (Some(l), v))
            .collect(),
        _ => bail!("give exactly one of --joints or --csv"),
    };
    let mut out = std::io::stdout().lock();
    if args.csv.is_some() && !args.json {
        writeln!(out, "line,x,y,z,q1,q2,q3,q4,cf1,cf4,cf6,cfx")?;
    }
    for (line, deg) in inputs {
        if !deg.iter().all(|d| d.is_finite()) {
            bail!(
                "{}joint angles must be finite",
                at(args.csv.as_deref(), line)
            );
        }
        let joints = Joints::from_degrees(deg);
        let pose = match &tool {
            Some(t) => model.forward_tcp(&joints, t),
            None => model.forward(&joints),
        };
        let conf = model.confdata(&joints).to_array();
        let (p, q) = pose_out(&pose);
        let frame = if tool.is_some() { "tcp" } else { "tool0" };
        if args.json {
            let mut v = json!({
                "robot": model.id().as_str(),
                "joints_deg": deg,
                "frame": frame,
                "pos_mm": p,
                "quat": q,
                "confdata": conf,
                "within_limits": model.within_limits(&joints, 1e-9),
            });
            if let Some(l) = line {
                v["line"] = json!(l);
            }
            writeln!(out, "{v}")?;
        } else if let Some(l) = line {
            writeln!(
                out,
                "{l},{},{},{},{},{},{},{},{},{},{},{}",
                p[0], p[1], p[2], q[0], q[1], q[2], q[3], conf[0], conf[1], conf[2], conf[3]
            )?;
        } else {
            writeln!(out, "robot:    {}", model.id())?;
            writeln!(out, "frame:    {frame}")?;
            writeln!(out, "pos_mm:   [{}]", fmt_list(&p, 4))?;
            writeln!(out, "quat:     [{}]", fmt_list(&q, 8))?;
            writeln!(
                out,
                "confdata: [{}, {}, {}, {}]",
                conf[0], conf[1], conf[2], conf[3]
            )?;
            if !model.within_limits(&joints, 1e-9) {
                writeln!(out, "note:     the joints are outside the robot's limits")?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Run `rosi3d ik`. Exit code 1 when a pose has no solution (the reason is printed).
///
/// # Errors
/// Bad input: unknown model, unparseable or missing numbers, a bad CSV file or line.
pub fn run_ik(args: &IkArgs) -> anyhow::Result<ExitCode> {
    quiet_broken_pipe(ik(args))
}

/// A closed stdout (`rosi3d ik ... | head`) ends the output quietly instead of as bad input.
fn quiet_broken_pipe(r: anyhow::Result<ExitCode>) -> anyhow::Result<ExitCode> {
    match r {
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(ExitCode::SUCCESS)
        }
        other => other,
    }
}

fn ik(args: &IkArgs) -> anyhow::Result<ExitCode> {
    let model = parse_model(&args.robot)?;
    let tool = args
        .tool
        .as_deref()
        .map(|t| parse_pose(t).context("--tool"))
        .transpose()?;
    let inputs: Vec<(Option<usize>, Pose, [f64; 7])> = match (&args.pose, &args.csv) {
        (Some(p), None) => {
            let raw = parse_numbers::<7>(p).context("--pose")?;
            vec![(None, pose_from_raw(&raw).context("--pose")?, raw)]
        }
        (None, Some(path)) => read_csv(path, &POSE_COLUMNS)?
            .into_iter()
            .map(|(l, raw)| {
                pose_from_raw(&raw)
                    .map(|p| (Some(l), p, raw))
                    .with_context(|| format!("{}:{l}", path.display()))
            })
            .collect::<anyhow::Result<_>>()?,
        _ => bail!("give exactly one of --pose or --csv"),
    };
    let opts = IkOptions::default();
    let mut all_ok = true;
    let mut out = std::io::stdout().lock();
    for (line, pose, raw) in inputs {
        let result = match &tool {
            Some(t) => model.inverse_tcp(&pose, t, &opts),
            None => model.inverse_with(&pose, &opts),
        };
        all_ok &= result.is_ok();
        let (p, q) = pose_out(&pose);
        if args.json {
            let mut v = json!({ "robot": model.id().as_str(), "pos_mm": p, "quat": q });
            if let Some(l) = line {
                v["line"] = json!(l);
            }
            match &result {
                Ok(sols) => {
                    v["reachable"] = json!(true);
                    v["count"] = json!(sols.len());
                    v["solutions"] = Value::Array(sols.iter().map(solution_json).collect());
                }
                Err(e) => {
                    v["reachable"] = json!(false);
                    v["reason"] = json!(reason_code(e));
                    v["message"] = json!(e.to_string());
                    v["solutions"] = json!([]);
                }
            }
            writeln!(out, "{v}")?;
        } else {
            if let Some(l) = line {
                writeln!(out, "# line {l}: pose [{}]", fmt_list(&raw, 4))?;
            } else {
                writeln!(out, "robot: {}", model.id())?;
            }
            match &result {
                Ok(sols) => {
                    writeln!(out, "{} solutions", sols.len())?;
                    writeln!(
                        out,
                        "{:>10} {:>10} {:>10} {:>10} {:>10} {:>10}  confdata        flags",
                        "j1", "j2", "j3", "j4", "j5", "j6"
                    )?;
                    for s in sols {
                        let d = s.joints.to_degrees();
                        let c = s.conf.to_array();
                        let conf = format!("[{}, {}, {}, {}]", c[0], c[1], c[2], c[3]);
                        writeln!(
                            out,
                            "{:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4}  {conf:<15} {}",
                            clean(d[0]),
                            clean(d[1]),
                            clean(d[2]),
                            clean(d[3]),
                            clean(d[4]),
                            clean(d[5]),
                            flags(s)
                        )?;
                    }
                }
                Err(e) => writeln!(out, "unreachable ({}): {e}", reason_code(e))?,
            }
        }
    }
    Ok(if all_ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn parse_model(s: &str) -> anyhow::Result<RobotModel> {
    let id: RobotModelId = s.parse().map_err(|e| anyhow!("--robot: {e}"))?;
    Ok(RobotModel::from_id(id))
}

/// Exactly `N` comma-separated numbers.
fn parse_numbers<const N: usize>(s: &str) -> anyhow::Result<[f64; N]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        bail!(
            "expected {N} comma-separated numbers, got {} in '{s}'",
            parts.len()
        );
    }
    let mut v = [0.0; N];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .map_err(|_| anyhow!("'{p}' is not a number"))?;
        if !slot.is_finite() {
            bail!("'{p}' is not a finite number");
        }
    }
    Ok(v)
}

/// A pose from x,y,z (mm) and an ABB quaternion; the quaternion must be (nearly) unit.
fn pose_from_raw(v: &[f64; 7]) -> anyhow::Result<Pose> {
    let n = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]).sqrt();
    if (n - 1.0).abs() > 1e-3 {
        bail!(
            "quaternion [{}, {}, {}, {}] is not normalised (norm {n:.6})",
            v[3],
            v[4],
            v[5],
            v[6]
        );
    }
    pose_from_wxyz(
        Point3::new(mm(v[0]), mm(v[1]), mm(v[2])),
        [v[3], v[4], v[5], v[6]],
    )
    .ok_or_else(|| anyhow!("pose is not finite"))
}

fn parse_pose(s: &str) -> anyhow::Result<Pose> {
    pose_from_raw(&parse_numbers::<7>(s)?)
}

/// Reads a CSV file whose header names the `columns` (any order, case-insensitive). Blank lines
/// and lines starting with `#` are skipped. Returns (1-based line number, values in `columns`
/// order).
fn read_csv<const N: usize>(
    path: &Path,
    columns: &[&str; N],
) -> anyhow::Result<Vec<(usize, [f64; N])>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let name = path.display();
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hline, header) = lines.next().ok_or_else(|| {
        anyhow!(
            "{name}: empty file (expected a header {})",
            columns.join(",")
        )
    })?;
    let names: Vec<String> = header
        .split(',')
        .map(|h| h.trim().to_ascii_lowercase())
        .collect();
    let mut index = [0usize; N];
    for (slot, col) in index.iter_mut().zip(columns) {
        *slot = names.iter().position(|n| n == col).ok_or_else(|| {
            anyhow!(
                "{name}:{hline}: header must name the columns {}; got '{header}'",
                columns.join(",")
            )
        })?;
    }
    let mut rows = Vec::new();
    for (ln, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            bail!(
                "{name}:{ln}: expected {} values, got {}",
                names.len(),
                cells.len()
            );
        }
        let mut v = [0.0; N];
        for ((slot, &i), col) in v.iter_mut().zip(&index).zip(columns) {
            let c = cells[i];
            *slot = c
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    anyhow!("{name}:{ln}: column {col}: '{c}' is not a finite number")
                })?;
        }
        rows.push((ln, v));
    }
    Ok(rows)
}

fn at(path: Option<&Path>, line: Option<usize>) -> String {
    match (path, line) {
        (Some(p), Some(l)) => format!("{}:{l}: ", p.display()),
        _ => String::new(),
    }
}

/// Position (mm, to 1e-9 mm) and ABB quaternion (q1 >= 0, to 1e-12) of a pose.
fn pose_out(p: &Pose) -> ([f64; 3], [f64; 4]) {
    let t = p.translation.vector;
    (
        [
            tidy(to_mm(t.x), 9),
            tidy(to_mm(t.y), 9),
            tidy(to_mm(t.z), 9),
        ],
        quat_to_wxyz(&p.rotation).map(|c| tidy(c, 12)),
    )
}

/// Round to `decimals` places (far below every tolerance; hides binary round-off such as
/// 939.9999999999999) and drop the sign of zero.
fn tidy(v: f64, decimals: i32) -> f64 {
    let f = 10f64.powi(decimals);
    let r = (v * f).round() / f;
    if r == 0.0 || !r.is_finite() {
        if v.is_finite() {
            0.0
        } else {
            v
        }
    } else {
        r
    }
}

/// Drop the sign of zero and round-off below 1e-12.
fn clean(v: f64) -> f64 {
    if v.abs() < 1e-12 {
        0.0
    } else {
        v
    }
}

fn fmt_list(v: &[f64], decimals: usize) -> String {
    v.iter()
        .map(|x| format!("{:.*}", decimals, clean(*x)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn solution_json(s: &IkSolution) -> Value {
    json!({
        "joints_deg": s.joints.to_degrees().map(|d| tidy(d, 10)),
        "confdata": s.conf.to_array(),
        "singular": { "wrist": s.singularity.wrist, "shoulder": s.singularity.shoulder, "elbow": s.singularity.elbow },
    })
}

fn flags(s: &IkSolution) -> String {
    let f = s.singularity;
    let mut v = Vec::new();
    if f.wrist {
        v.push("wrist-singular");
    }
    if f.shoulder {
        v.push("shoulder-singular");
    }
    if f.elbow {
        v.push("elbow-singular");
    }
    v.join(",")
}

fn reason_code(e: &IkError) -> &'static str {
    match e {
        IkError::OutOfReach { .. } => "out_of_reach",
        IkError::JointLimit { .. } => "joint_limit",
        IkError::CoupledLimit { .. } => "coupled_limit",
        IkError::NonFinitePose => "non_finite",
        IkError::NoMatchingConf { .. } => "no_matching_conf",
        _ => "internal",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_parse_strictly() {
        assert_eq!(
            parse_numbers::<3>("1, -2.5,3e1").unwrap(),
            [1.0, -2.5, 30.0]
        );
        assert!(parse_numbers::<3>("1,2").is_err());
        assert!(parse_numbers::<3>("1,2,x").is_err());
        assert!(parse_numbers::<3>("1,2,inf").is_err());
    }

    #[test]
    fn tidy_rounds_binary_noise() {
        assert_eq!(tidy(939.9999999999999, 9), 940.0);
        assert_eq!(tidy(-1e-15, 9).to_string(), "0");
        assert_eq!(tidy(1.23456789012, 9), 1.23456789);
    }

    #[test]
    fn quaternion_must_be_unit() {
        assert!(pose_from_raw(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]).is_ok());
        assert!(pose_from_raw(&[0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]).is_err());
        assert!(pose_from_raw(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    }
}
