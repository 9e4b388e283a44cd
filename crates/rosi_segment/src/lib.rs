#![doc = include_str!("../README.md")]

mod frame;
mod grow;
mod optimise;

use rosi_core::math::Vector3;
use rosi_core::mesh::{Topology, TriMesh};
use rosi_core::units::deg;
use rosi_core::{CadFaceId, FaceId, PatchId, Warnings};
use serde::{Deserialize, Serialize};

pub use frame::{patch_frame, PatchFrame};

/// The stage name used for warnings.
pub const STAGE: &str = "segment";

/// Options of [`segment`] (SI units: radians, square metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SegmentOptions {
    /// Largest angle between the normals of two edge-adjacent triangles of one patch (rad).
    /// Default 20° (the default cell's process parameters).
    pub angle_tolerance: f64,
    /// Every face of a patch deviates from the patch's reference normal by less than this (rad).
    /// Default 90°, so every patch has a border (a sphere becomes at least two patches).
    pub max_reference_deviation: f64,
    /// Patches smaller than this are merged into their best neighbour (m²). Default
    /// 0.0025 m² = (default spray radius 50 mm)².
    pub min_patch_area: f64,
    /// Patches narrower than this — twice their area over their border length, the width of a
    /// strip — are merged like tiny ones into a neighbour whose reference normal admits all
    /// their faces and lies within 75° of their mean normal (m). A raster across such a strip
    /// is all links; its neighbour's strokes run over it instead. A narrow patch without such a
    /// neighbour (a plate's side wall) stays, without a warning. Default 20 mm (a rounded edge
    /// a remeshed triangle or two wide, as on the demonstrator).
    pub min_patch_width: f64,
    /// Faces with `n · up` below this are not paintable (they face down towards the holder,
    /// where the guns working from above cannot aim) and get no patch; `None` keeps every face
    /// that is not resting on the holder. Default `Some(-0.5)` (more than 120° from up).
    pub down_facing_limit: Option<f64>,
    /// Faces resting on the holder are never paintable: `n · up < −cos(contact_angle)` and every
    /// vertex within [`SegmentOptions::contact_tolerance`] of the table top (rad). Default 5°.
    pub contact_angle: f64,
    /// Height band above the table top in which a face counts as resting on it (m). Default
    /// 1 mm.
    pub contact_tolerance: f64,
    /// Height of the table top along `up` (m); `None`: the lowest vertex of the mesh (a part
    /// placed on its holder rests on it). Default `None`.
    pub table_height: Option<f64>,
    /// Boundary wiggles of a patch along its sweep direction smaller than this are ignored by
    /// the sliceability check (m); the check uses at least twice the mean edge length of the
    /// mesh, because region-grown borders are jagged by about one edge. Default 10 mm.
    pub monotone_tolerance: f64,
    /// The up direction of the part on its holder (unit). Default +z.
    pub up: Vector3,
    /// Restrict painting to these CAD faces (ignored, with a warning, when the mesh carries no
    /// CAD face ids). Default `None`: every face.
    pub cad_faces: Option<Vec<CadFaceId>>,
    /// Never paint these CAD faces (ignored, with a warning, when the mesh carries no CAD face
    /// ids). Default none.
    pub skip_cad_faces: Vec<CadFaceId>,
    /// Rounds of hole cutting before giving up on a patch (with a warning). Default 8.
    pub max_split_rounds: usize,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        Self {
            angle_tolerance: deg(20.0),
            max_reference_deviation: deg(90.0),
            min_patch_area: 0.0025,
            min_patch_width: 0.020,
            down_facing_limit: Some(-0.5),
            contact_angle: deg(5.0),
            contact_tolerance: 0.001,
            table_height: None,
            monotone_tolerance: 0.010,
            up: Vector3::z(),
            cad_faces: None,
            skip_cad_faces: Vec::new(),
            max_split_rounds: 8,
        }
    }
}

impl SegmentOptions {
    /// These options with `angle_tolerance` set (rad).
    #[must_use]
    pub fn with_angle_tolerance(mut self, angle_tolerance: f64) -> Self {
        self.angle_tolerance = angle_tolerance;
        self
    }

    /// These options with `min_patch_area` set (m²).
    #[must_use]
    pub fn with_min_patch_area(mut self, min_patch_area: f64) -> Self {
        self.min_patch_area = min_patch_area;
        self
    }
}

/// One patch: an edge-connected, simply connected set of faces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Patch {
    /// Its id (its index in [`Segmentation::patches`]).
    pub id: PatchId,
    /// Its faces, in increasing id order.
    pub faces: Vec<FaceId>,
    /// Total area (m²).
    pub area: f64,
    /// Area-weighted mean normal (unit; the reference normal when the normals cancel out).
    pub mean_normal: Vector3,
    /// The normal every face of the patch stays within
    /// [`SegmentOptions::max_reference_deviation`] of (unit; the seed face's normal).
    pub reference_normal: Vector3,
    /// The face the patch was grown from (or, for a piece cut off a patch, its smallest face).
    pub seed: FaceId,
}

/// The result of [`segment`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segmentation {
    /// The patch of every face; `None` for faces that are not painted.
    pub patch_of_face: Vec<Option<PatchId>>,
    /// The patches, ordered by their smallest face id.
    pub patches: Vec<Patch>,
    /// The faces that are not painted (facing the holder, or outside the selected CAD faces),
    /// in increasing id order.
    pub excluded: Vec<FaceId>,
}

impl Segmentation {
    /// The patch `id`, if it exists.
    #[must_use]
    pub fn patch(&self, id: PatchId) -> Option<&Patch> {
        self.patches.get(id.idx())
    }

    /// The summed area of all patches (m²).
    #[must_use]
    pub fn painted_area(&self) -> f64 {
        self.patches.iter().map(|p| p.area).sum()
    }

    /// The frame (oriented box) of patch `id`; `None` for an unknown id.
    #[must_use]
    pub fn frame(&self, mesh: &TriMesh, id: PatchId) -> Option<PatchFrame> {
        let p = self.patch(id)?;
        patch_frame(mesh, &p.faces, &p.reference_normal)
    }
}

/// Split `mesh` into patches that are good for raster paths.
///
/// 1. Not paintable, so excluded: faces resting on the holder (facing down within
///    [`SegmentOptions::contact_angle`] and within [`SegmentOptions::contact_tolerance`] of the
///    table top — always), faces facing down more than [`SegmentOptions::down_facing_limit`]
///    allows, and faces outside the selected CAD faces. Give the mesh in the world (holder)
///    frame, so that `up` is the table normal.
/// 2. Region growing over edge-adjacent triangles, never across feature edges, while the angle
///    between neighbours stays below the angle tolerance and the angle to the patch's reference
///    normal below [`SegmentOptions::max_reference_deviation`]. Seeds are taken flattest first
///    (largest normal deviation to the edge neighbours, ties by face id); each seed first floods
///    its smooth region (angle tolerance only) and then grows the patch from the face of that
///    region closest to its mean normal, so a dome becomes one patch centred on its top.
/// 3. Patches smaller than [`SegmentOptions::min_patch_area`] are merged into the neighbour
///    with the longest shared border whose reference normal admits all their faces (they may
///    cross feature edges here); a tiny patch without such a neighbour stays (warning). Strips
///    narrower than [`SegmentOptions::min_patch_width`] are merged the same way, into a
///    neighbour facing their way (within 75° of their mean normal), or stay.
/// 4. Patch optimisation: a patch with inner boundary loops (holes) is cut along its sweep
///    direction (the frame's `u`) through the middle of every hole; a hole-free patch whose
///    border is not monotone along `u` (a cutting plane perpendicular to `u` would cross the
///    border more than twice, beyond [`SegmentOptions::monotone_tolerance`]) is cut along `u`
///    through every extra extremum; then every patch is split into edge-connected components;
///    repeated until every patch is a sliceable disc.
///
/// Deterministic: the same mesh and options give the same segmentation.
///
/// # Examples
/// ```
/// use rosi_core::Warnings;
/// use rosi_segment::{segment, SegmentOptions};
/// use rosi_shapes::{generate, ShapeKind, ShapeOptions};
///
/// let cube = generate(ShapeKind::Cube, &ShapeOptions::default().with_target_triangles(1200));
/// let mut warnings = Warnings::new();
/// let seg = segment(&cube, &SegmentOptions::default(), &mut warnings);
/// assert_eq!(seg.patches.len(), 5); // the bottom rests on the holder
/// ```
#[must_use]
pub fn segment(mesh: &TriMesh, opts: &SegmentOptions, warnings: &mut Warnings) -> Segmentation {
    let nf = mesh.face_count();
    let topo = Topology::build(mesh);
    let normals: Vec<Option<Vector3>> = mesh.face_ids().map(|f| mesh.face_normal(f)).collect();

    // 1. Paintable faces.
    let up = opts.up.try_normalize(1e-300).unwrap_or_else(Vector3::z);
    let mut paintable = vec![true; nf];
    let table = opts.table_height.unwrap_or_else(|| {
        mesh.positions()
            .iter()
            .map(|p| p.coords.dot(&up))
            .fold(f64::INFINITY, f64::min)
    });
    let cos_contact = opts.contact_angle.cos();
    for (f, (p, n)) in paintable.iter_mut().zip(&normals).enumerate() {
        let Some(n) = n else { continue };
        let h = n.dot(&up);
        let on_holder = h < -cos_contact
            && mesh
                .face(FaceId::from_idx(f))
                .iter()
                .all(|&v| mesh.position(v).coords.dot(&up) - table <= opts.contact_tolerance);
        if on_holder || opts.down_facing_limit.is_some_and(|limit| h < limit) {
            *p = false;
        }
    }
    if opts.cad_faces.is_some() || !opts.skip_cad_faces.is_empty() {
        match mesh.cad_selection(opts.cad_faces.as_deref(), &opts.skip_cad_faces) {
            Some(keep) => {
                for (p, k) in paintable.iter_mut().zip(keep) {
                    *p &= k;
                }
            }
            None => warnings.push(
                STAGE,
                "no-cad-faces",
                "the mesh carries no CAD face ids; the CAD face selection is ignored",
            ),
        }
    }

    // The mesh's feature edges are few: look each up instead of every edge in the set.
    let mut feature = vec![false; topo.edge_count()];
    for k in mesh.feature_edges() {
        if let Some(e) = topo.find_edge(k.a, k.b) {
            feature[e.idx()] = true;
        }
    }
    let smooth = grow::smooth_neighbours(&topo, &feature, &paintable, &normals);
    let ctx = grow::Context {
        mesh,
        topo: &topo,
        normals: &normals,
        paintable: &paintable,
        smooth: &smooth,
    };

    // 2. Region growing.
    let mut labels = grow::grow(&ctx, opts);
    // 3. Tiny patches.
    optimise::merge_tiny(&ctx, opts, &mut labels, warnings);
    // 4. Holes and components.
    optimise::split_holes(&ctx, opts, &mut labels, warnings);

    optimise::finish(&ctx, &labels)
}
