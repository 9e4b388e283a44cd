//! The collision scene of `rosi_collision` as the search's [`CollisionCheck`].

use rosi_collision::{MotionFault, RobotIndex, Scene};
use rosi_robot::Joints;

use crate::CollisionCheck;

fn index(robot: usize) -> Option<RobotIndex> {
    u8::try_from(robot).ok().map(RobotIndex)
}

impl CollisionCheck for Scene {
    /// The robot against the part, the table, the floor, itself and the other robot at home,
    /// with the margins of a motion check (half a step on the clearance): a target accepted here
    /// is not rejected again by the check of every motion into it.
    fn pose_free(&self, robot: usize, joints: &Joints) -> bool {
        index(robot)
            .filter(|r| r.get() < self.robot_count())
            .is_some_and(|r| self.check_path(r, std::slice::from_ref(joints)).is_free())
    }

    fn collision_of(&self, robot: usize, joints: &Joints) -> Option<String> {
        let r = index(robot).filter(|r| r.get() < self.robot_count())?;
        match self.check_path(r, std::slice::from_ref(joints)).fault? {
            MotionFault::Collision { collision, .. } => Some(collision.to_string()),
            other => Some(format!("{other:?}")),
        }
    }

    fn motion_collision(&self, robot: usize, samples: &[Joints]) -> Option<String> {
        let r = index(robot).filter(|r| r.get() < self.robot_count())?;
        match self.check_path(r, samples).fault? {
            MotionFault::Collision { s, collision, .. } => {
                Some(format!("{collision} at {:.0} % of the move", 100.0 * s))
            }
            other => Some(format!("{other:?}")),
        }
    }

    /// The samples joined by joint interpolation, checked by the scene's own conservative
    /// sampling (no body point moves more than its step between checks).
    fn motion_free(&self, robot: usize, samples: &[Joints]) -> bool {
        index(robot)
            .filter(|r| r.get() < self.robot_count())
            .is_some_and(|r| self.check_path(r, samples).is_free())
    }
}
