//! RoSi3D motion planning (work in progress: see issue 7).
