//! RoSi3D collision scene (work in progress: see issue 7).
