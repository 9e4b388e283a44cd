//! Typed ids. Each is a `u32` index into the owning container; no sentinels (use `Option`).

use serde::{Deserialize, Serialize};

macro_rules! typed_id {
    ($(#[$m:meta])* $name:ident) => {
        $(#[$m])*
        #[derive(
            Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
        )]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl $name {
            /// The id as a `usize` index.
            #[inline]
            #[must_use]
            pub fn idx(self) -> usize {
                self.0 as usize
            }

            /// The id of index `i`.
            ///
            /// # Panics
            /// If `i` does not fit in `u32` (meshes are limited to 2³² elements).
            #[inline]
            #[must_use]
            pub fn from_idx(i: usize) -> Self {
                Self(u32::try_from(i).expect("index exceeds u32"))
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}", self.0)
            }
        }
    };
}

typed_id!(
    /// A vertex of a [`crate::mesh::TriMesh`].
    VertexId
);
typed_id!(
    /// A triangle of a [`crate::mesh::TriMesh`].
    FaceId
);
typed_id!(
    /// An undirected edge of a [`crate::mesh::Topology`].
    EdgeId
);
typed_id!(
    /// The B-rep face of the CAD model a triangle came from.
    CadFaceId
);
typed_id!(
    /// A segmentation patch.
    PatchId
);
typed_id!(
    /// A connected component of a mesh.
    ComponentId
);
