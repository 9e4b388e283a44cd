//! The collision scene of `rosi_collision` as the search's [`CollisionCheck`].

use rosi_collision::{RobotIndex, Scene};
use rosi_robot::Joints;

use crate::CollisionCheck;

fn index(robot: usize) -> Option<RobotIndex> {
    u8::try_from(robot).ok().map(RobotIndex)
}

impl CollisionCheck for Scene {
    /// The robot against the part, the table, the floor, itself and the other robot at home.
    fn pose_free(&self, robot: usize, joints: &Joints) -> bool {
        index(robot)
            .filter(|r| r.get() < self.robot_count())
            .is_some_and(|r| self.check_pose(r, joints).is_free())
    }

    fn collision_of(&self, robot: usize, joints: &Joints) -> Option<String> {
        let r = index(robot).filter(|r| r.get() < self.robot_count())?;
        self.check_pose(r, joints).collision.map(|c| c.to_string())
    }

    /// The samples joined by joint interpolation, checked by the scene's own conservative
    /// sampling (no body point moves more than its step between checks).
    fn motion_free(&self, robot: usize, samples: &[Joints]) -> bool {
        index(robot)
            .filter(|r| r.get() < self.robot_count())
            .is_some_and(|r| self.check_path(r, samples).is_free())
    }
}
