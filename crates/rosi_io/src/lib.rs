//! rosi_io
