//! rosi_cell
