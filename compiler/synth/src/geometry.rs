//! Small geometry helpers: building poses, minimum-jerk interpolation, and the mirror across
//! the demonstrator's sagittal plane.
//!
//! The world frame is Z up; the demonstrator stands at the origin facing +x, with the right
//! hand on the −y side. Every pose is an [`Isometry3`] in metres.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// A rigid-body pose: metres and a unit quaternion.
pub type Pose = Isometry3<f64>;

/// A pose at `(x, y, z)` turned by `yaw` radians about the vertical axis.
pub fn at(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

/// A pose from a position and roll, pitch, yaw (radians, applied about x, then y, then z).
pub fn rpy(position: [f64; 3], roll: f64, pitch: f64, yaw: f64) -> Pose {
    Isometry3::from_parts(
        Translation3::new(position[0], position[1], position[2]),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// The pose translated by `delta` in the world frame.
pub fn shifted(pose: &Pose, delta: Vector3<f64>) -> Pose {
    Isometry3::from_parts(
        Translation3::from(pose.translation.vector + delta),
        pose.rotation,
    )
}

/// The minimum-jerk time law: 0 at `s = 0`, 1 at `s = 1`, with zero velocity and
/// acceleration at both ends (`10 s³ − 15 s⁴ + 6 s⁵`). `s` is clamped to `[0, 1]`.
pub fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

/// The pose a fraction `s` of the way from `a` to `b`: linear in position, along the
/// shortest rotation in orientation. Never panics (no ambiguous slerp).
pub fn interpolate(a: &Pose, b: &Pose, s: f64) -> Pose {
    let position = a.translation.vector.lerp(&b.translation.vector, s);
    let relative = a.rotation.inverse() * b.rotation;
    let rotation = a.rotation * UnitQuaternion::from_scaled_axis(relative.scaled_axis() * s);
    Isometry3::from_parts(Translation3::from(position), rotation)
}

/// The reflection of a pose across the demonstrator's sagittal plane (y → −y).
///
/// A reflection of a right-handed frame is left-handed, so the frame is reflected and then
/// its y axis flipped back: the result is the proper rotation `M R M` with `M = diag(1, −1, 1)`,
/// which is the quaternion `(−qx, qy, −qz, qw)`. It composes: `mirror(a · b) = mirror(a) ·
/// mirror(b)`, so a grasp offset mirrors with its hand and object.
pub fn mirror(pose: &Pose) -> Pose {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    Isometry3::from_parts(
        Translation3::new(t.x, -t.y, t.z),
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(q.w, -q.i, q.j, -q.k)),
    )
}

/// Distance between the origins of two poses.
pub fn distance(a: &Pose, b: &Pose) -> f64 {
    (a.translation.vector - b.translation.vector).norm()
}

/// The seven numbers of a pose, `[x, y, z, qx, qy, qz, qw]`, with the quaternion's `w` made
/// non-negative (q and −q are the same rotation; one sign keeps outputs comparable).
pub fn components(pose: &Pose) -> [f64; 7] {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    [
        t.x,
        t.y,
        t.z,
        sign * q.i,
        sign * q.j,
        sign * q.k,
        sign * q.w,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_jerk_ends_at_rest() {
        assert_eq!(min_jerk(0.0), 0.0);
        assert_eq!(min_jerk(1.0), 1.0);
        assert!((min_jerk(0.5) - 0.5).abs() < 1e-12);
        let h = 1e-6;
        assert!((min_jerk(h) - min_jerk(0.0)) / h < 1e-6);
    }

    #[test]
    fn mirror_composes_and_is_an_involution() {
        let a = rpy([0.3, -0.2, 0.9], 0.3, -0.4, 1.1);
        let b = rpy([0.05, 0.02, -0.01], -0.7, 0.2, 0.4);
        let lhs = mirror(&(a * b));
        let rhs = mirror(&a) * mirror(&b);
        assert!((lhs.translation.vector - rhs.translation.vector).norm() < 1e-12);
        assert!(lhs.rotation.angle_to(&rhs.rotation) < 1e-12);
        let back = mirror(&mirror(&a));
        assert!(back.rotation.angle_to(&a.rotation) < 1e-12);
    }

    #[test]
    fn interpolation_hits_both_ends() {
        let a = rpy([0.0, 0.0, 0.0], 0.0, 0.0, 0.0);
        let b = rpy([1.0, 2.0, 3.0], 0.5, 0.1, 3.0);
        let end = interpolate(&a, &b, 1.0);
        assert!((end.translation.vector - b.translation.vector).norm() < 1e-12);
        assert!(end.rotation.angle_to(&b.rotation) < 1e-9);
    }
}
