//! rosi_job
