//! RoSi3D I/O layer: mesh files ([`mesh`]: STL, OBJ, PLY) and the project file ([`project`]).
//! Readers take `impl Read`, writers `impl Write`; path helpers are thin wrappers; saves are
//! atomic. Errors name the file, the place and what is wrong.

pub mod mesh;
pub mod project;
