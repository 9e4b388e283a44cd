//! Mesh repair (placeholder signatures; implementation follows).
use super::TriMesh;

/// Options of [`weld`].
#[derive(Clone, Copy, Debug)]
pub struct WeldOptions {
    /// Absolute tolerance in metres; `None` = relative.
    pub tolerance_m: Option<f64>,
    /// Relative tolerance (fraction of the bounding-box diagonal) used when `tolerance_m` is `None`.
    pub relative_tolerance: f64,
}

impl Default for WeldOptions {
    fn default() -> Self {
        Self { tolerance_m: None, relative_tolerance: 1e-7 }
    }
}

/// Merge vertices closer than the tolerance. Returns the number of vertices removed.
pub fn weld(mesh: &mut TriMesh, opts: &WeldOptions) -> usize {
    let _ = (mesh, opts);
    todo!()
}
