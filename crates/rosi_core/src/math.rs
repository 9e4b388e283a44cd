//! The one seam for third-party math types. Everything is `f64`, SI units.

/// A point in 3-D space (metres).
pub type Point3 = nalgebra::Point3<f64>;
/// A 3-D vector (metres, or unit-less for directions).
pub type Vector3 = nalgebra::Vector3<f64>;
/// A unit direction vector.
pub type UnitVector3 = nalgebra::Unit<nalgebra::Vector3<f64>>;
/// A unit quaternion (rotation).
pub type UnitQuaternion = nalgebra::UnitQuaternion<f64>;
/// A rotation matrix.
pub type Rotation3 = nalgebra::Rotation3<f64>;
/// A 3-D translation.
pub type Translation3 = nalgebra::Translation3<f64>;
/// A rigid transform (rotation + translation); the pose of a frame in its parent frame.
pub type Pose = nalgebra::Isometry3<f64>;
/// A 3×3 matrix.
pub type Matrix3 = nalgebra::Matrix3<f64>;
/// A 4×4 homogeneous matrix.
pub type Matrix4 = nalgebra::Matrix4<f64>;

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Point3,
    /// Largest corner.
    pub max: Point3,
}

impl Aabb {
    /// The box of a set of points; `None` when the set is empty.
    #[must_use]
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point3>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut b = Self {
            min: first,
            max: first,
        };
        for p in it {
            b.grow(p);
        }
        Some(b)
    }

    /// Enlarge the box to contain `p`.
    pub fn grow(&mut self, p: &Point3) {
        self.min = self.min.inf(p);
        self.max = self.max.sup(p);
    }

    /// The edge lengths of the box.
    #[must_use]
    pub fn extent(&self) -> Vector3 {
        self.max - self.min
    }

    /// The length of the box diagonal.
    #[must_use]
    pub fn diagonal(&self) -> f64 {
        self.extent().norm()
    }

    /// The centre of the box.
    #[must_use]
    pub fn center(&self) -> Point3 {
        nalgebra::center(&self.min, &self.max)
    }
}

/// A pose from a position and an ABB-ordered quaternion `[w, x, y, z]` (normalised here).
/// Returns `None` for a zero or non-finite quaternion.
#[must_use]
pub fn pose_from_wxyz(position: Point3, q: [f64; 4]) -> Option<Pose> {
    if !q.iter().all(|c| c.is_finite()) || !position.coords.iter().all(|c| c.is_finite()) {
        return None;
    }
    let quat = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
    let norm = quat.norm();
    if norm < 1e-12 {
        return None;
    }
    Some(Pose::from_parts(
        Translation3::from(position.coords),
        UnitQuaternion::new_unchecked(quat / norm),
    ))
}

/// The ABB-ordered quaternion `[w, x, y, z]` of a rotation, with `w >= 0`.
#[must_use]
pub fn quat_to_wxyz(q: &UnitQuaternion) -> [f64; 4] {
    let mut v = [q.w, q.i, q.j, q.k];
    if v[0] < 0.0 || (v[0] == 0.0 && first_nonzero_negative(&v[1..])) {
        for c in &mut v {
            *c = -*c;
        }
    }
    v
}

fn first_nonzero_negative(v: &[f64]) -> bool {
    v.iter().find(|c| **c != 0.0).is_some_and(|c| *c < 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_round_trip_keeps_w_non_negative() {
        let q = UnitQuaternion::from_euler_angles(0.3, -2.9, 1.0);
        let wxyz = quat_to_wxyz(&q);
        assert!(wxyz[0] >= 0.0);
        let p = pose_from_wxyz(Point3::origin(), wxyz).unwrap();
        assert!(p.rotation.angle_to(&q) < 1e-12);
        let neg = quat_to_wxyz(&UnitQuaternion::new_unchecked(-*q.quaternion()));
        assert_eq!(wxyz, neg);
    }

    #[test]
    fn zero_quaternion_is_rejected() {
        assert!(pose_from_wxyz(Point3::origin(), [0.0; 4]).is_none());
        assert!(pose_from_wxyz(Point3::origin(), [f64::NAN, 0.0, 0.0, 1.0]).is_none());
    }
}
