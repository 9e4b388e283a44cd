//! `rosi3d` — the RoSi3D command line.
fn main() {}
