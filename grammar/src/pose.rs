//! Pose literals: from what a person writes (`(8.2, 231.4, -13.6) mm rpy(-1.2, 0.9, -92.6)
//! deg`) to the IR's canonical text (`duet_ir::pose_text`), and back: the most readable
//! literal that lowers to exactly a given canonical text.

use duet_ir::{Pose, parse_pose_text, pose_text};
use nalgebra::{Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

use crate::ast::{Ident, Number, PoseLit, Rotation, Span, Translation};

/// A problem with a pose literal: where, what, and how to fix it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PoseProblem {
    /// The part that is wrong.
    pub span: Span,
    /// What is wrong.
    pub message: String,
    /// How to write it instead.
    pub help: String,
}

fn problem(span: Span, message: impl Into<String>, help: impl Into<String>) -> PoseProblem {
    PoseProblem {
        span,
        message: message.into(),
        help: help.into(),
    }
}

fn value(number: &Number) -> Result<f64, PoseProblem> {
    number
        .text
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            problem(
                number.span,
                "this number is too large",
                "write a finite number",
            )
        })
}

/// Metres from a length in `unit`.
fn metres(number: &Number, unit: &Ident) -> Result<f64, PoseProblem> {
    let v = value(number)?;
    match unit.text.as_str() {
        "m" => Ok(v),
        "cm" => Ok(v / 100.0),
        "mm" => Ok(v / 1000.0),
        other => Err(problem(
            unit.span,
            format!("`{other}` is not a unit of length"),
            "the units of length are m, cm and mm",
        )),
    }
}

/// Radians from an angle in `unit`.
fn radians(number: &Number, unit: &Ident) -> Result<f64, PoseProblem> {
    let v = value(number)?;
    match unit.text.as_str() {
        "deg" => Ok(v.to_radians()),
        "rad" => Ok(v),
        other => Err(problem(
            unit.span,
            format!("`{other}` is not a unit of angle"),
            "the units of angle are deg and rad",
        )),
    }
}

/// The rigid pose a literal means.
pub fn pose_of(literal: &PoseLit) -> Result<Pose, PoseProblem> {
    let PoseLit::Parts {
        translation,
        rotation,
    } = literal
    else {
        return Ok(Pose::identity());
    };
    let translation = match translation {
        Some(Translation { xyz, unit }) => Translation3::new(
            metres(&xyz[0], unit)?,
            metres(&xyz[1], unit)?,
            metres(&xyz[2], unit)?,
        ),
        None => Translation3::identity(),
    };
    let rotation = match rotation {
        None => UnitQuaternion::identity(),
        Some(Rotation::Rpy { angles, unit }) => UnitQuaternion::from_euler_angles(
            radians(&angles[0], unit)?,
            radians(&angles[1], unit)?,
            radians(&angles[2], unit)?,
        ),
        Some(Rotation::Quat(q)) => {
            let quaternion =
                Quaternion::new(value(&q[3])?, value(&q[0])?, value(&q[1])?, value(&q[2])?);
            if !(quaternion.norm() >= 1e-9 && quaternion.norm().is_finite()) {
                let span = Span::new(q[0].span.start, q[3].span.end);
                return Err(problem(
                    span,
                    "a quaternion of length zero is no rotation",
                    "write a unit quaternion (qx, qy, qz, qw), e.g. quat(0, 0, 0, 1)",
                ));
            }
            UnitQuaternion::from_quaternion(quaternion)
        }
        Some(Rotation::Axis { axis, angle, unit }) => {
            let vector = Vector3::new(value(&axis[0])?, value(&axis[1])?, value(&axis[2])?);
            if !(vector.norm() >= 1e-9 && vector.norm().is_finite()) {
                let span = Span::new(axis[0].span.start, axis[2].span.end);
                return Err(problem(
                    span,
                    "an axis of length zero has no direction",
                    "write the direction to turn about, e.g. axis(0, 0, 1) 90 deg",
                ));
            }
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(vector), radians(angle, unit)?)
        }
    };
    Ok(Pose::from_parts(translation, rotation))
}

/// The canonical text (`x;y;z;qx;qy;qz;qw`) of a literal.
pub fn text_of(literal: &PoseLit) -> Result<String, PoseProblem> {
    pose_of(literal).map(|pose| pose_text(&pose))
}

fn number(text: &str) -> Number {
    Number {
        text: text.to_owned(),
        span: Span::default(),
    }
}

fn unit(text: &str) -> Ident {
    Ident {
        text: text.to_owned(),
        span: Span::default(),
    }
}

/// A plain decimal `text` multiplied by 1000, by moving the point: `0.008243` → `8.243`.
/// `None` for anything but `-?digits(.digits)?`.
pub fn times_thousand(text: &str) -> Option<String> {
    let (negative, digits) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    if int.is_empty()
        || !int.bytes().all(|b| b.is_ascii_digit())
        || !frac.bytes().all(|b| b.is_ascii_digit())
        || (digits.contains('.') && frac.is_empty())
    {
        return None;
    }
    let mut frac = frac.to_owned();
    while frac.len() < 3 {
        frac.push('0');
    }
    let (moved, rest) = frac.split_at(3);
    let whole = format!("{int}{moved}");
    let whole = whole.trim_start_matches('0');
    let whole = if whole.is_empty() { "0" } else { whole };
    let rest = rest.trim_end_matches('0');
    let mut out = String::new();
    if negative && (whole != "0" || !rest.is_empty()) {
        out.push('-');
    }
    out.push_str(whole);
    if !rest.is_empty() {
        out.push('.');
        out.push_str(rest);
    }
    Some(out)
}

/// `value` with `decimals` places, trailing zeros dropped, never `-0`.
fn decimal(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    };
    if text == "-0" { "0".to_owned() } else { text }
}

/// The most readable literal that lowers to exactly `text`: `identity`; a translation in
/// millimetres; roll/pitch/yaw in degrees with as few decimals as reproduce the quaternion;
/// else the quaternion itself. `None` when `text` is not in canonical form (print it quoted).
pub fn readable(text: &str) -> Option<PoseLit> {
    let pose = parse_pose_text(text)?;
    if pose_text(&pose) != text {
        return None;
    }
    if text == "0;0;0;0;0;0;1" {
        return Some(PoseLit::Identity);
    }
    let parts: Vec<&str> = text.split(';').collect();
    let [x, y, z, qx, qy, qz, qw] = parts.as_slice() else {
        return None;
    };
    let same = |literal: &PoseLit, range: std::ops::Range<usize>| {
        text_of(literal).is_ok_and(|lowered| {
            let lowered: Vec<&str> = lowered.split(';').collect();
            lowered.get(range.clone()) == parts.get(range)
        })
    };
    let translation = if [x, y, z].iter().all(|v| **v == "0") {
        None
    } else {
        let in_mm = [x, y, z].map(|v| times_thousand(v));
        let candidate = match in_mm {
            [Some(x), Some(y), Some(z)] => Some(Translation {
                xyz: [number(&x), number(&y), number(&z)],
                unit: unit("mm"),
            }),
            _ => None,
        };
        let fits = |translation: &Translation| {
            same(
                &PoseLit::Parts {
                    translation: Some(translation.clone()),
                    rotation: None,
                },
                0..3,
            )
        };
        match candidate.filter(fits) {
            Some(mm) => Some(mm),
            None => Some(Translation {
                xyz: [number(x), number(y), number(z)],
                unit: unit("m"),
            }),
        }
    };
    let rotation = if [qx, qy, qz].iter().all(|v| **v == "0") && *qw == "1" {
        None
    } else {
        let (roll, pitch, yaw) = pose.rotation.euler_angles();
        let degrees = [roll, pitch, yaw].map(f64::to_degrees);
        let rpy = (1..=7).find_map(|decimals| {
            let rotation = Rotation::Rpy {
                angles: degrees.map(|angle| number(&decimal(angle, decimals))),
                unit: unit("deg"),
            };
            let literal = PoseLit::Parts {
                translation: None,
                rotation: Some(rotation.clone()),
            };
            same(&literal, 3..7).then_some(rotation)
        });
        Some(
            rpy.unwrap_or_else(|| Rotation::Quat([number(qx), number(qy), number(qz), number(qw)])),
        )
    };
    let literal = PoseLit::Parts {
        translation,
        rotation,
    };
    // The parts were checked one by one; the whole must give the same text too.
    (text_of(&literal).ok().as_deref() == Some(text)).then_some(literal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_point_moves_three_places() {
        for (metres, mm) in [
            ("0.008243", "8.243"),
            ("-0.012632", "-12.632"),
            ("0.09309", "93.09"),
            ("1", "1000"),
            ("0", "0"),
            ("1.5", "1500"),
            ("-0.0005", "-0.5"),
            ("12.000001", "12000.001"),
        ] {
            assert_eq!(times_thousand(metres).as_deref(), Some(mm), "{metres}");
        }
        assert_eq!(times_thousand("1e3"), None);
        assert_eq!(times_thousand("1."), None);
    }

    #[test]
    fn readable_poses_lower_to_the_same_text() {
        for text in [
            "0.008243;0.231433;-0.013593;-0.000544;-0.014975;-0.722646;0.691056",
            "0;0;0;0;0;0;1",
            "0.1;0;0;0;0;0;1",
            "0;0;0;0;0;0.707107;0.707107",
            "-0.012632;-0.002894;0.09309;0.045844;-0.031043;0.014606;0.998359",
            "0;0;0;0;0;0;-1",
        ] {
            let literal = readable(text).expect("canonical");
            assert_eq!(text_of(&literal).expect("lowers"), text);
        }
        assert!(readable("0.1; 0;0;0;0;0;1").is_none());
    }
}
