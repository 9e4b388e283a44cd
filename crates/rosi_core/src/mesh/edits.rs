//! Corrections a user makes to a part's mesh by CAD face: paint a sheet from its other side,
//! mark or clear the borders between CAD faces as feature edges.

use super::{Topology, TriMesh};
use crate::{CadFaceId, FaceId};

/// What [`flip_sheets`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FlipReport {
    /// Open sheets whose faces were all reversed.
    pub flipped_sheets: usize,
    /// Closed shells that hold a selected CAD face and were left as they are (a closed shell
    /// is painted from outside).
    pub closed_kept: usize,
}

/// Reverse every face of each open edge-connected sheet that holds a face of one of the CAD
/// faces `ids`: normals are consistent per sheet after repair, so a sheet is flipped whole.
/// Closed shells are kept. `None` when the mesh carries no CAD face ids.
pub fn flip_sheets(mesh: &mut TriMesh, ids: &[CadFaceId]) -> Option<FlipReport> {
    let cad = mesh.cad_faces()?.to_vec();
    let mut report = FlipReport::default();
    if ids.is_empty() {
        return Some(report);
    }
    let topo = Topology::build(mesh);
    let (comp, n) = topo.components();
    let mut picked = vec![false; n];
    for (f, c) in cad.iter().enumerate() {
        if ids.contains(c) {
            picked[comp[f].0 as usize] = true;
        }
    }
    let mut open = vec![false; n];
    for e in topo.boundary_edges() {
        if let Some(f) = topo.edge_faces(e).first() {
            open[comp[f.idx()].0 as usize] = true;
        }
    }
    for (&p, &o) in picked.iter().zip(&open) {
        if p && o {
            report.flipped_sheets += 1;
        } else if p {
            report.closed_kept += 1;
        }
    }
    for (f, c) in comp.iter().enumerate() {
        let c = c.0 as usize;
        if picked[c] && open[c] {
            mesh.flip_face(FaceId::from_idx(f));
        }
    }
    Some(report)
}

/// One border between two CAD faces to mark as a feature line (`feature`) or to clear.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BorderEdit {
    /// The CAD faces on either side.
    pub faces: [CadFaceId; 2],
    /// Mark (`true`) or clear (`false`).
    pub feature: bool,
}

/// What [`set_cad_borders`] did to one border.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BorderReport {
    /// Edges between the two CAD faces (0: they do not meet).
    pub edges: usize,
    /// Of those, edges whose mark changed.
    pub changed: usize,
}

/// Mark or clear the edges between the CAD faces of each of `borders` as feature edges, in
/// order (a later edit of the same border wins); one report per border. `None` when the mesh
/// carries no CAD face ids.
pub fn set_cad_borders(mesh: &mut TriMesh, borders: &[BorderEdit]) -> Option<Vec<BorderReport>> {
    let cad = mesh.cad_faces()?.to_vec();
    let mut reports = vec![BorderReport::default(); borders.len()];
    if borders.is_empty() {
        return Some(reports);
    }
    let topo = Topology::build(mesh);
    for (e, key) in topo.edges().iter().enumerate() {
        let fs = topo.edge_faces(crate::EdgeId::from_idx(e));
        for (edit, report) in borders.iter().zip(&mut reports) {
            let [a, b] = edit.faces;
            let on = |c: CadFaceId| fs.iter().any(|f| cad[f.idx()] == c);
            if on(a) && on(b) {
                report.edges += 1;
                if mesh.is_feature_edge(key.a, key.b) != edit.feature {
                    mesh.set_feature_edge(key.a, key.b, edit.feature);
                    report.changed += 1;
                }
            }
        }
    }
    Some(reports)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use crate::math::Point3;

    /// A square sheet (CAD face 0, two triangles) beside a closed tetrahedron (CAD faces 1
    /// and 2), apart.
    fn sheet_and_tetra() -> TriMesh {
        let p = |x: f64, y: f64, z: f64| Point3::new(x, y, z);
        let positions = vec![
            p(0.0, 0.0, 0.0),
            p(1.0, 0.0, 0.0),
            p(1.0, 1.0, 0.0),
            p(0.0, 1.0, 0.0),
            p(5.0, 0.0, 0.0),
            p(6.0, 0.0, 0.0),
            p(5.0, 1.0, 0.0),
            p(5.0, 0.0, 1.0),
        ];
        let faces = vec![
            [0, 1, 2],
            [0, 2, 3],
            [4, 6, 5],
            [4, 5, 7],
            [4, 7, 6],
            [5, 6, 7],
        ];
        let mut m = TriMesh::from_arrays(positions, faces).unwrap();
        let ids = [0, 0, 1, 1, 2, 2].map(CadFaceId).to_vec();
        m.set_cad_faces(Some(ids)).unwrap();
        m
    }

    #[test]
    fn a_sheet_is_flipped_whole_and_a_closed_shell_kept() {
        let mut m = sheet_and_tetra();
        let before: Vec<_> = m.face_ids().map(|f| m.face_normal(f).unwrap()).collect();
        let r = flip_sheets(&mut m, &[CadFaceId(0), CadFaceId(2)]).unwrap();
        assert_eq!(
            r,
            FlipReport {
                flipped_sheets: 1,
                closed_kept: 1
            }
        );
        for (f, n) in m.face_ids().zip(&before) {
            let now = m.face_normal(f).unwrap();
            let expect = if f.idx() < 2 { -n } else { *n };
            assert!((now - expect).norm() < 1e-12, "face {f:?}");
        }
        assert!(flip_sheets(
            &mut TriMesh::from_arrays(vec![Point3::origin(); 3], vec![[0, 1, 2]]).unwrap(),
            &[CadFaceId(0)]
        )
        .is_none());
    }

    #[test]
    fn borders_between_two_cad_faces_are_marked_and_cleared() {
        let mut m = sheet_and_tetra();
        let edit = |a: u32, b: u32, feature: bool| BorderEdit {
            faces: [CadFaceId(a), CadFaceId(b)],
            feature,
        };
        let report = |edges: usize, changed: usize| BorderReport { edges, changed };
        // Faces 2, 3 (CAD 1) and 4, 5 (CAD 2) of the tetrahedron: of its six edges, one lies
        // inside each CAD face and four between them.
        assert_eq!(
            set_cad_borders(&mut m, &[edit(1, 2, true)]),
            Some(vec![report(4, 4)])
        );
        assert_eq!(m.feature_edges().len(), 4);
        assert_eq!(
            set_cad_borders(&mut m, &[edit(2, 1, true)]),
            Some(vec![report(4, 0)])
        );
        // The sheet and the tetrahedron do not meet; clearing the border undoes the marks.
        assert_eq!(
            set_cad_borders(&mut m, &[edit(0, 1, true), edit(1, 2, false)]),
            Some(vec![report(0, 0), report(4, 4)])
        );
        assert!(m.feature_edges().is_empty());
    }
}
