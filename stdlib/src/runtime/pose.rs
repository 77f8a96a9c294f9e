//! Rigid poses and their text form `x;y;z;qx;qy;qz;qw` (metres, unit quaternion), the form in
//! which plans pass poses between nodes.
//!
//! The runtime has its own parser because a generated plan project depends on `duet-stdlib`
//! only; it reads exactly what the compiler's `pose_text` writes, and rejects everything that
//! is not a finite pose with a non-zero quaternion (which it normalises).

use std::fmt;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// A rigid pose: a rotation then a translation, in metres.
pub type Pose = Isometry3<f64>;

/// Why a pose text was rejected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PoseError {
    /// The text as given (shortened to 80 characters).
    pub text: String,
    /// What was wrong.
    pub why: String,
}

impl fmt::Display for PoseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "bad pose '{}': {}; expected x;y;z;qx;qy;qz;qw",
            self.text, self.why
        )
    }
}

impl std::error::Error for PoseError {}

/// Parses `x;y;z;qx;qy;qz;qw`. Whitespace around fields is allowed; the quaternion is
/// normalised.
pub fn parse_pose(text: &str) -> Result<Pose, PoseError> {
    let error = |why: String| PoseError {
        text: text.chars().take(80).collect(),
        why,
    };
    let mut values = [0.0_f64; 7];
    let mut count = 0;
    for field in text.split(';') {
        if count == 7 {
            return Err(error("more than 7 fields".into()));
        }
        let value: f64 = field
            .trim()
            .parse()
            .map_err(|_| error(format!("field {} is not a number", count + 1)))?;
        if !value.is_finite() {
            return Err(error(format!("field {} is not finite", count + 1)));
        }
        values[count] = value;
        count += 1;
    }
    if count != 7 {
        return Err(error(format!("{count} fields")));
    }
    let [x, y, z, qx, qy, qz, qw] = values;
    let quaternion = Quaternion::new(qw, qx, qy, qz);
    let norm = quaternion.norm();
    if norm.is_nan() || norm <= 1e-9 || !norm.is_finite() {
        return Err(error("the quaternion is zero".into()));
    }
    Ok(Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_quaternion(quaternion),
    ))
}

/// The text form of a pose, six decimals (micrometres), as the compiler writes it.
pub fn pose_text(pose: &Pose) -> String {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    let fields = [t.x, t.y, t.z, q.i, q.j, q.k, q.w];
    let texts: Vec<String> = fields
        .iter()
        .map(|value| {
            // Six decimals, without a trailing zero run and never "-0".
            let rounded = (value * 1e6).round() / 1e6;
            let rounded = if rounded == 0.0 { 0.0 } else { rounded };
            let mut text = format!("{rounded:.6}");
            while text.ends_with('0') {
                text.pop();
            }
            if text.ends_with('.') {
                text.pop();
            }
            text
        })
        .collect();
    texts.join(";")
}

/// Distance between the origins of two poses (m).
pub fn position_error(a: &Pose, b: &Pose) -> f64 {
    (a.translation.vector - b.translation.vector).norm()
}

/// Angle of the rotation that takes `a`'s orientation to `b`'s (rad, 0..π).
pub fn rotation_error(a: &Pose, b: &Pose) -> f64 {
    a.rotation.angle_to(&b.rotation)
}

/// The pose `s` of the way from `a` to `b`: position on the straight line, orientation on the
/// shortest great arc (slerp), `s` in 0..1.
pub fn interpolate(a: &Pose, b: &Pose, s: f64) -> Pose {
    let translation = a.translation.vector.lerp(&b.translation.vector, s);
    // `try_slerp` fails only for opposite orientations (angle π), where any arc is shortest.
    let rotation = a
        .rotation
        .try_slerp(&b.rotation, s, 1e-12)
        .unwrap_or_else(|| {
            let axis = a.rotation * Vector3::x_axis();
            a.rotation * UnitQuaternion::from_axis_angle(&axis, std::f64::consts::PI * s)
        });
    Pose::from_parts(Translation3::from(translation), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_round_trips() {
        let pose = parse_pose("0.008243;0.231433;-0.013593;-0.000544;-0.014975;-0.722646;0.691056")
            .unwrap();
        let again = parse_pose(&pose_text(&pose)).unwrap();
        assert!(position_error(&pose, &again) < 1e-6);
        assert!(rotation_error(&pose, &again) < 1e-5);
        assert_eq!(pose_text(&Pose::identity()), "0;0;0;0;0;0;1");
    }

    #[test]
    fn bad_texts_are_errors() {
        for bad in [
            "",
            "1;2;3",
            "1;2;3;0;0;0;1;5",
            "a;0;0;0;0;0;1",
            "0;0;0;0;0;0;0",
            "NaN;0;0;0;0;0;1",
            "inf;0;0;0;0;0;1",
        ] {
            let error = parse_pose(bad).unwrap_err();
            assert!(
                error.to_string().contains("expected x;y;z;qx;qy;qz;qw"),
                "{bad}"
            );
        }
        // A quaternion that is not unit is normalised.
        let pose = parse_pose(" 1 ; 2 ; 3 ; 0 ; 0 ; 0 ; 2 ").unwrap();
        assert!((pose.rotation.quaternion().norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn interpolation_ends_at_both_poses() {
        let a = parse_pose("0;0;0;0;0;0;1").unwrap();
        let b = parse_pose("1;0;0;0;0;1;0").unwrap();
        assert!(position_error(&interpolate(&a, &b, 0.0), &a) < 1e-12);
        assert!(position_error(&interpolate(&a, &b, 1.0), &b) < 1e-12);
        assert!(rotation_error(&interpolate(&a, &b, 1.0), &b) < 1e-9);
        assert!(
            (rotation_error(&interpolate(&a, &b, 0.5), &a) - std::f64::consts::FRAC_PI_2).abs()
                < 1e-9
        );
    }
}
