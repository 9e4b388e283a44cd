//! rosi_shapes
