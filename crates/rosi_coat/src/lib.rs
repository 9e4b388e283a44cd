//! RoSi3D coating simulation (work in progress: see issue 8).
