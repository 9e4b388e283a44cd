//! Import options.

use std::ffi::OsString;
use std::path::PathBuf;
use std::time::Duration;

/// How to launch the worker process that runs OpenCASCADE.
///
/// The worker is run as `program args… INPUT OUTPUT key=value…`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorkerCommand {
    /// The executable.
    pub program: PathBuf,
    /// Arguments put before the input path (e.g. a sub-command of a program that embeds the
    /// worker through [`crate::run_worker`]).
    pub args: Vec<OsString>,
}

impl WorkerCommand {
    /// The `rosi3d-cad-worker` binary at `program`.
    #[must_use]
    pub fn new(program: impl Into<PathBuf>) -> Self {
        Self {
            program: program.into(),
            args: Vec::new(),
        }
    }

    /// The same with arguments before the input path.
    #[must_use]
    pub fn with_args(mut self, args: impl IntoIterator<Item = impl Into<OsString>>) -> Self {
        self.args = args.into_iter().map(Into::into).collect();
        self
    }
}

/// Options of [`crate::import_path`]. All lengths in metres, angles in radians.
#[derive(Clone, Debug, PartialEq)]
pub struct CadImportOptions {
    /// Absolute linear (chordal) deflection of the triangulation; `None` = relative to the part
    /// size (see `relative_linear_deflection`). Default `None`.
    pub linear_deflection_m: Option<f64>,
    /// Linear deflection as a fraction of the bounding-box diagonal, used when
    /// `linear_deflection_m` is `None`. Default `5e-4` (0.05 %): keeps the mesh area within
    /// ~0.3 % and closed volumes within ~0.5 % of the B-rep on the sample parts.
    pub relative_linear_deflection: f64,
    /// Angular deflection of the triangulation (max. angle between the normals of adjacent
    /// triangles along a curved face). Default `0.35` rad (20°).
    pub angular_deflection_rad: f64,
    /// Sew faces that belong to no solid (surface models, IGES) and make closed sewn shells into
    /// outward-oriented solids. Default `true`.
    pub sew: bool,
    /// Absolute sewing tolerance; `None` = `relative_sewing_tolerance` × diagonal. Default `None`.
    pub sewing_tolerance_m: Option<f64>,
    /// Sewing tolerance as a fraction of the bounding-box diagonal. Default `1e-4`.
    pub relative_sewing_tolerance: f64,
    /// Absolute welding tolerance for the vertices that adjacent faces share; `None` =
    /// `relative_weld_tolerance` × diagonal. Default `None`.
    pub weld_tolerance_m: Option<f64>,
    /// Welding tolerance as a fraction of the bounding-box diagonal. Default `1e-6`
    /// (OpenCASCADE gives both faces of an edge the same edge nodes, so they match closely).
    pub relative_weld_tolerance: f64,
    /// A CAD face border is a feature edge where the surface normals of the two faces differ by
    /// more than this. Default `25°`.
    pub feature_angle_rad: f64,
    /// Also mark every border between faces of different surface types. Default `true`.
    pub feature_on_surface_type_change: bool,
    /// A face whose mesh area differs from its B-rep area by more than this fraction is reported
    /// as a warning. Default `0.05`.
    pub face_area_warning: f64,
    /// Keep the rest of the model when some faces fail to mesh (they are listed in the report);
    /// otherwise such a file is an error. Default `false`.
    pub allow_partial: bool,
    /// Time limit of the worker process. Default 120 s.
    pub timeout: Duration,
    /// Mesh faces in parallel inside the worker. Default `false`.
    pub parallel_meshing: bool,
    /// The worker to run; `None` = `ROSI3D_CAD_WORKER`, else `rosi3d-cad-worker` next to the
    /// current executable or in its parent folder. Default `None`.
    pub worker: Option<WorkerCommand>,
}

impl Default for CadImportOptions {
    fn default() -> Self {
        Self {
            linear_deflection_m: None,
            relative_linear_deflection: 5e-4,
            angular_deflection_rad: 0.35,
            sew: true,
            sewing_tolerance_m: None,
            relative_sewing_tolerance: 1e-4,
            weld_tolerance_m: None,
            relative_weld_tolerance: 1e-6,
            feature_angle_rad: 25f64.to_radians(),
            feature_on_surface_type_change: true,
            face_area_warning: 0.05,
            allow_partial: false,
            timeout: Duration::from_secs(120),
            parallel_meshing: false,
            worker: None,
        }
    }
}

impl CadImportOptions {
    /// Check that every number is finite and in range.
    pub(crate) fn validate(&self) -> Result<(), String> {
        fn pos(name: &str, v: f64) -> Result<(), String> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a positive finite number, got {v}"))
            }
        }
        if let Some(v) = self.linear_deflection_m {
            pos("linear_deflection_m", v)?;
        }
        pos(
            "relative_linear_deflection",
            self.relative_linear_deflection,
        )?;
        pos("angular_deflection_rad", self.angular_deflection_rad)?;
        if let Some(v) = self.sewing_tolerance_m {
            pos("sewing_tolerance_m", v)?;
        }
        pos("relative_sewing_tolerance", self.relative_sewing_tolerance)?;
        if let Some(v) = self.weld_tolerance_m {
            pos("weld_tolerance_m", v)?;
        }
        pos("relative_weld_tolerance", self.relative_weld_tolerance)?;
        if !(self.feature_angle_rad.is_finite() && self.feature_angle_rad >= 0.0) {
            return Err(format!(
                "feature_angle_rad must be ≥ 0, got {}",
                self.feature_angle_rad
            ));
        }
        pos("face_area_warning", self.face_area_warning)?;
        if self.timeout.is_zero() {
            return Err("timeout must be positive".into());
        }
        Ok(())
    }
}
