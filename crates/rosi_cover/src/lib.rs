//! RoSi3D coverage paths (work in progress: see issue 6).
