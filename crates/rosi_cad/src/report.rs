//! What an import found and did.

use std::collections::BTreeMap;
use std::fmt;

use rosi_core::CadFaceId;
use serde::Serialize;

/// The CAD exchange formats read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum CadFormat {
    /// ISO 10303-21 (STEP AP203, AP214, AP242).
    Step,
    /// IGES 5.x.
    Iges,
}

impl CadFormat {
    /// The format a file name's extension stands for (`.step`, `.stp`, `.p21`, `.iges`, `.igs`;
    /// any case).
    #[must_use]
    pub fn from_extension(ext: &str) -> Option<Self> {
        match ext.to_ascii_lowercase().as_str() {
            "step" | "stp" | "p21" => Some(Self::Step),
            "iges" | "igs" => Some(Self::Iges),
            _ => None,
        }
    }

    /// The format a path's extension stands for (see [`CadFormat::from_extension`]); lets callers
    /// route `.step`/`.iges` workpieces to [`crate::import_path`] and everything else to the mesh
    /// readers.
    #[must_use]
    pub fn from_path(path: &std::path::Path) -> Option<Self> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(Self::from_extension)
    }

    /// The format the first bytes of a file show, if they show one clearly.
    #[must_use]
    pub fn sniff(head: &[u8]) -> Option<Self> {
        let text = String::from_utf8_lossy(head);
        let trimmed = text.trim_start_matches('\u{feff}').trim_start();
        if trimmed.starts_with("ISO-10303-21") {
            return Some(Self::Step);
        }
        // IGES: fixed 80-column records, the section letter in column 73 ('S' or 'G' first).
        let first = text.lines().next().unwrap_or("");
        let b = first.as_bytes();
        if b.len() >= 73 && matches!(b[72], b'S' | b'G') {
            return Some(Self::Iges);
        }
        None
    }

    /// `"STEP"` or `"IGES"`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Step => "STEP",
            Self::Iges => "IGES",
        }
    }
}

impl fmt::Display for CadFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The geometric type of a B-rep face's surface (OpenCASCADE's `GeomAbs_SurfaceType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SurfaceType {
    /// A plane.
    Plane,
    /// A circular cylinder.
    Cylinder,
    /// A circular cone.
    Cone,
    /// A sphere.
    Sphere,
    /// A torus.
    Torus,
    /// A Bézier surface.
    Bezier,
    /// A B-spline (NURBS) surface.
    BSpline,
    /// A surface of revolution.
    Revolution,
    /// A surface of linear extrusion.
    Extrusion,
    /// An offset surface.
    Offset,
    /// Anything else.
    Other,
}

impl SurfaceType {
    pub(crate) fn from_occt(t: i32) -> Self {
        match t {
            0 => Self::Plane,
            1 => Self::Cylinder,
            2 => Self::Cone,
            3 => Self::Sphere,
            4 => Self::Torus,
            5 => Self::Bezier,
            6 => Self::BSpline,
            7 => Self::Revolution,
            8 => Self::Extrusion,
            9 => Self::Offset,
            _ => Self::Other,
        }
    }
}

/// How serious a reader message is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Severity {
    /// Information (e.g. sewing statistics).
    Info,
    /// A warning of the reader or of a processing step.
    Warning,
    /// A fail reported by the reader (the entity may be lost or approximated).
    Fail,
}

/// One message of the reader (load or transfer check) or of healing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CadMessage {
    /// How serious.
    pub severity: Severity,
    /// The entity number in the file model, when the message names one.
    pub entity: Option<u32>,
    /// The entity's label in the file (`#123` in STEP, `D45` in IGES), when known.
    pub label: Option<String>,
    /// The text, prefixed with the phase (`load:`, `transfer:`).
    pub text: String,
}

impl fmt::Display for CadMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.label {
            Some(l) => write!(f, "{l}: {}", self.text),
            None => f.write_str(&self.text),
        }
    }
}

/// A B-rep face that produced no triangles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FaceFailure {
    /// The face.
    pub face: CadFaceId,
    /// Its surface type.
    pub surface_type: SurfaceType,
    /// Its B-rep area (m²).
    pub area_m2: f64,
}

/// Wall-clock time per phase, in seconds.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PhaseTimes {
    /// Parsing the file (OCCT `ReadFile`).
    pub read_s: f64,
    /// Transferring the roots to a B-rep shape.
    pub transfer_s: f64,
    /// Orienting solids, sewing and orienting sewn shells.
    pub heal_s: f64,
    /// Triangulating (BRepMesh).
    pub mesh_s: f64,
    /// Extracting triangles, normals, areas and topology from OCCT.
    pub extract_s: f64,
    /// The worker process from spawn to exit, including the phases above.
    pub worker_s: f64,
    /// Finding feature edges.
    pub features_s: f64,
    /// Welding the face meshes together.
    pub weld_s: f64,
    /// All of [`crate::import_path`].
    pub total_s: f64,
}

/// What an import found and did. Lengths in metres.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CadImportReport {
    /// The format read.
    pub format: CadFormat,
    /// The OpenCASCADE version of the worker.
    pub occt_version: String,
    /// Root entities for transfer.
    pub roots: usize,
    /// Roots transferred.
    pub roots_transferred: usize,
    /// Solids after healing (including the ones sewing made).
    pub solids: usize,
    /// Solids made from closed sewn shells.
    pub sewn_solids: usize,
    /// Shells after healing.
    pub shells: usize,
    /// Closed shells among them.
    pub closed_shells: usize,
    /// Faces in no shell.
    pub free_faces: usize,
    /// B-rep faces (= the range of [`CadFaceId`]s).
    pub cad_faces: usize,
    /// B-rep edges.
    pub cad_edges: usize,
    /// Groups of B-rep faces connected through shared edges.
    pub brep_components: usize,
    /// Faces per surface type.
    pub faces_by_surface_type: BTreeMap<SurfaceType, usize>,
    /// The surface type of each CAD face, indexed by [`CadFaceId`].
    pub face_surface_types: Vec<SurfaceType>,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Vertices of the welded mesh.
    pub vertices: usize,
    /// Vertices removed by welding.
    pub welded_vertices: usize,
    /// Edge-connected components of the welded mesh.
    pub mesh_components: usize,
    /// Feature edges marked.
    pub feature_edges: usize,
    /// Bounding-box diagonal of the model (m).
    pub bbox_diagonal_m: f64,
    /// Linear deflection used (m).
    pub linear_deflection_m: f64,
    /// Angular deflection used (rad).
    pub angular_deflection_rad: f64,
    /// Sewing tolerance used (m).
    pub sewing_tolerance_m: f64,
    /// Welding tolerance used (m).
    pub weld_tolerance_m: f64,
    /// B-rep surface area (m²).
    pub brep_area_m2: f64,
    /// Mesh surface area (m²).
    pub mesh_area_m2: f64,
    /// `mesh_area / brep_area − 1`.
    pub area_deviation: f64,
    /// Volume of the B-rep solids (m³).
    pub brep_volume_m3: f64,
    /// Signed volume of the mesh (m³; positive = outward).
    pub mesh_volume_m3: f64,
    /// Faces that failed to mesh.
    pub failures: Vec<FaceFailure>,
    /// Load fails reported by the reader.
    pub load_fails: usize,
    /// Load warnings reported by the reader.
    pub load_warnings: usize,
    /// Transfer fails.
    pub transfer_fails: usize,
    /// Transfer warnings.
    pub transfer_warnings: usize,
    /// Reader and healing messages (the first 500).
    pub messages: Vec<CadMessage>,
    /// Time per phase.
    pub times: PhaseTimes,
}
