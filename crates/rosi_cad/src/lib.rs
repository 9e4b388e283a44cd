//! rosi_cad
