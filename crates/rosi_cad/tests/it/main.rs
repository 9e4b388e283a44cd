//! Integration tests of rosi_cad: the sample files, malformed inputs, the worker process.

mod fixtures;
mod malformed;
mod samples;
mod util;
