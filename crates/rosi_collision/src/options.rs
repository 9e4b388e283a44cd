//! Options of the collision scene.

use crate::SceneError;

/// Tolerances of the collision checks (SI units). Every field has a documented default.
///
/// # Examples
/// ```
/// let o = rosi_collision::CollisionOptions {
///     clearance_m: 0.02,
///     ..Default::default()
/// };
/// assert_eq!(o.max_step_m, 0.005);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionOptions {
    /// Smallest gap allowed between any two bodies (m), on top of the link margin. Default
    /// 10 mm.
    pub clearance_m: f64,
    /// Margin added around every robot link shape (m) for cables and dress packs the coarse
    /// link geometry omits; `None` (default) takes the robot model's
    /// [`rosi_robot::RobotModel::clearance_m`] (50 mm for the built-in models).
    pub link_margin_m: Option<f64>,
    /// The nozzle (TCP) may come no closer to the workpiece than this fraction of the task's
    /// stand-off. Default 0.5; 0 disables the nozzle check.
    pub nozzle_standoff_fraction: f64,
    /// Motion checks sample so that no point of any body moves more than this between two
    /// samples (m). Default 5 mm. Every sample is checked with half this step added to the
    /// clearance (the whole step for pairs of moving bodies), so a collision between two
    /// samples is not missed.
    pub max_step_m: f64,
    /// Check non-adjacent links of the same robot against each other. Default on.
    pub self_collision: bool,
    /// Height of the floor plane in the world (m), checked for every body above link 1;
    /// `None` disables it. Default `Some(0.0)`.
    pub floor_z_m: Option<f64>,
    /// Node spacing of the signed distance grid around the workpiece that answers most
    /// capsule–part tests without the BVH (m; exact either way, the grid only decides the
    /// cases far enough from the clearance). `None` disables it. Default 30 mm (coarsened so
    /// that the grid has at most about two million nodes).
    pub distance_grid_m: Option<f64>,
}

impl Default for CollisionOptions {
    fn default() -> Self {
        Self {
            clearance_m: 0.010,
            link_margin_m: None,
            nozzle_standoff_fraction: 0.5,
            max_step_m: 0.005,
            self_collision: true,
            floor_z_m: Some(0.0),
            distance_grid_m: Some(0.03),
        }
    }
}

impl CollisionOptions {
    /// Check the ranges.
    ///
    /// # Errors
    /// [`SceneError::InvalidOption`] naming the field.
    pub fn validate(&self) -> Result<(), SceneError> {
        let bad = |field: &'static str, value: f64| SceneError::InvalidOption { field, value };
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(bad("clearance_m", self.clearance_m));
        }
        if let Some(m) = self.link_margin_m {
            if !(m.is_finite() && m >= 0.0) {
                return Err(bad("link_margin_m", m));
            }
        }
        let f = self.nozzle_standoff_fraction;
        if !(f.is_finite() && (0.0..=1.0).contains(&f)) {
            return Err(bad("nozzle_standoff_fraction", f));
        }
        if !(self.max_step_m.is_finite() && self.max_step_m > 0.0) {
            return Err(bad("max_step_m", self.max_step_m));
        }
        if let Some(z) = self.floor_z_m {
            if !z.is_finite() {
                return Err(bad("floor_z_m", z));
            }
        }
        if let Some(g) = self.distance_grid_m {
            if !(g.is_finite() && g >= 0.001) {
                return Err(bad("distance_grid_m", g));
            }
        }
        Ok(())
    }
}
