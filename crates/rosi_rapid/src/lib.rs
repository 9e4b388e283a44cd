//! RoSi3D RAPID export (work in progress: see issue 7).
