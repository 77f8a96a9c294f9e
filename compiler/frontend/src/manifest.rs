//! The scene manifest: what the recording alone cannot say.
//!
//! ```toml
//! [hands]
//! right = "RightHand"
//! left = "LeftHand"
//!
//! [units]
//! length = "mm"            # for formats that do not declare units (canonical CSV, MCAP, BVH)
//!
//! [bvh]                    # skeleton joints to read as entities of their own
//! joints = ["RightHand"]
//!
//! [objects]
//! ignore = ["calibration_wand"]
//! aliases = { obj_17 = "cup" }
//!
//! [robots.arm_x]           # the two Panda bases, in the recording's fixed frame
//! position = [0.0, -0.4, 0.0]
//! yaw_deg = 0.0
//!
//! [analysis]
//! max_gap_s = 0.25
//!
//! [runtime]                # what the simulated arms do (duet simulate)
//! speed_scale = 0.3
//! ```
//!
//! Every table is optional. An unknown key is an error that names its line and suggests the
//! closest valid key. Names of entities are kept with their spans so that a name that is not
//! in the recording can be reported at its line.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use crate::{LengthUnit, Place, ReadError};

/// A parsed scene manifest.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Which entities are the hands.
    #[serde(default)]
    pub hands: Hands,
    /// Units of formats that do not declare them.
    #[serde(default)]
    pub units: Units,
    /// Object aliases and entities to ignore.
    #[serde(default)]
    pub objects: Objects,
    /// BVH skeletons: joints read as entities.
    #[serde(default)]
    pub bvh: Bvh,
    /// The two robot arms.
    #[serde(default)]
    pub robots: Robots,
    /// Overrides of analysis parameters (conditioning, detection, coordination).
    #[serde(default)]
    pub analysis: ParameterTable,
    /// Overrides of the runtime's parameters (`duet simulate`, the report's replica, and the
    /// compiler's grasp retargeting, which plans for the same arms).
    #[serde(default)]
    pub runtime: ParameterTable,
}

/// `[hands]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hands {
    /// The entity that is the right hand.
    pub right: Option<Spanned<String>>,
    /// The entity that is the left hand.
    pub left: Option<Spanned<String>>,
}

/// `[units]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    /// `"m"`, `"dm"`, `"cm"` or `"mm"`.
    pub length: Option<Spanned<String>>,
}

/// `[bvh]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bvh {
    /// Joints whose forward-kinematics pose is an entity of its own (`"RightHand"`, or
    /// `"rightHand/INDEX_MCP"` when the name is in several skeletons); `[hands]` can name them.
    #[serde(default)]
    pub joints: Vec<Spanned<String>>,
}

/// `[objects]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Objects {
    /// Entities to leave out of the analysis (calibration wands, markers on the table).
    #[serde(default)]
    pub ignore: Vec<Spanned<String>>,
    /// Display names: recording name → name used in plans and reports.
    #[serde(default)]
    pub aliases: BTreeMap<String, Spanned<String>>,
}

/// `[robots]`: the two Pandas.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robots {
    /// The first arm.
    pub arm_x: Option<Robot>,
    /// The second arm.
    pub arm_y: Option<Robot>,
}

/// One robot arm's placement.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Base position in the recording's fixed frame, metres.
    pub position: [f64; 3],
    /// Rotation of the base about the vertical axis, degrees.
    #[serde(default)]
    pub yaw_deg: f64,
    /// Network address of the arm's controller, for real execution.
    pub host: Option<String>,
}

/// `[analysis]` or `[runtime]`: parameter overrides by name, each a number in the physical
/// unit its name ends with (`_s`, `_m`, `_bits`, `_m_per_s`, `_hz`).
///
/// The names, their units and ranges belong to the passes that read them: the driver's
/// parameter registry checks them (with [`ManifestFile::check_parameter_keys`], which reports
/// an unknown name at its line with the closest valid one) and sets them.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(transparent)]
pub struct ParameterTable {
    /// Every override, by name.
    pub values: BTreeMap<String, Spanned<f64>>,
}

impl ParameterTable {
    /// The override of `name`, if the manifest sets it.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.get(name).map(|value| *value.get_ref())
    }
}

/// A manifest together with its text, so that spans can be turned into line numbers.
#[derive(Debug, Clone)]
pub struct ManifestFile {
    /// The manifest's path as the user named it.
    pub file: String,
    /// Its text.
    pub text: String,
    /// The parsed manifest.
    pub manifest: Manifest,
}

impl ManifestFile {
    /// The 1-based line of a byte span of the manifest text.
    pub fn line_of(&self, span: &Range<usize>) -> u64 {
        line_of(&self.text, span.start)
    }

    /// An error at the line of `span`.
    pub fn error_at(&self, span: &Range<usize>, message: impl Into<String>) -> ReadError {
        ReadError::new(self.file.clone(), Place::Line(self.line_of(span)), message)
    }

    /// Checks that every key of the parameter table `[name]` (`table`) is one of `valid`; an
    /// unknown key is an error at its line naming the closest.
    pub fn check_parameter_keys(
        &self,
        name: &str,
        table: &ParameterTable,
        valid: &[&str],
    ) -> Result<(), ReadError> {
        for (key, value) in &table.values {
            if valid.contains(&key.as_str()) {
                continue;
            }
            let mut expected = format!("one of {}", valid.join(", "));
            if let Some(closest) = crate::suggest::closest(key, valid.iter().copied()) {
                expected.push_str(&format!(" (did you mean '{closest}'?)"));
            }
            return Err(self
                .error_at(&value.span(), format!("unknown key '{key}' in [{name}]"))
                .expected(expected));
        }
        Ok(())
    }

    /// The `[bvh] joints` the manifest asks for, each with its line.
    pub fn bvh_joints(&self) -> Vec<crate::bvh::JointRequest> {
        self.manifest
            .bvh
            .joints
            .iter()
            .map(|joint| crate::bvh::JointRequest {
                name: joint.get_ref().clone(),
                file: self.file.clone(),
                line: self.line_of(&joint.span()),
            })
            .collect()
    }

    /// The length unit, if the manifest gives one.
    pub fn length_unit(&self) -> Result<Option<LengthUnit>, ReadError> {
        let Some(length) = &self.manifest.units.length else {
            return Ok(None);
        };
        LengthUnit::parse(length.get_ref())
            .map(Some)
            .ok_or_else(|| {
                self.error_at(
                    &length.span(),
                    format!("[units] length: unknown unit '{}'", length.get_ref()),
                )
                .expected("\"m\", \"dm\", \"cm\" or \"mm\"")
            })
    }
}

/// Parses a manifest. `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<ManifestFile, ReadError> {
    let manifest: Manifest =
        toml::from_str(text).map_err(|error| toml_error(file, text, &error))?;
    let parsed = ManifestFile {
        file: file.to_owned(),
        text: text.to_owned(),
        manifest,
    };
    check_values(&parsed)?;
    Ok(parsed)
}

/// Valid keys of each table, for suggestions.
const TABLE_KEYS: &[(&str, &[&str])] = &[
    (
        "",
        &[
            "hands", "units", "objects", "bvh", "robots", "analysis", "runtime",
        ],
    ),
    ("hands", &["right", "left"]),
    ("units", &["length"]),
    ("objects", &["ignore", "aliases"]),
    ("bvh", &["joints"]),
    ("robots", &["arm_x", "arm_y"]),
    ("robot", &["position", "yaw_deg", "host"]),
];

fn toml_error(file: &str, text: &str, error: &toml::de::Error) -> ReadError {
    let line = error.span().map_or(1, |span| line_of(text, span.start));
    let message = error.message().trim().to_owned();
    // serde reports unknown keys as "unknown field `x`, expected ..."; say it in our words and
    // add the closest valid key.
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((key, expected)) = rest.split_once('`')
    {
        let valid: Vec<&str> = expected
            .split('`')
            .enumerate()
            .filter(|(index, _)| index % 2 == 1)
            .map(|(_, name)| name)
            .collect();
        let table = TABLE_KEYS
            .iter()
            .find(|(_, keys)| !valid.is_empty() && keys.iter().copied().eq(valid.iter().copied()))
            .map(|(table, _)| *table);
        let mut error = ReadError::new(
            file,
            Place::Line(line),
            match table {
                Some("") => format!("unknown table '{key}'"),
                Some("robot") => format!("unknown key '{key}' in a [robots] arm"),
                Some(table) => format!("unknown key '{key}' in [{table}]"),
                None => format!("unknown key '{key}'"),
            },
        );
        let mut expected = format!("one of {}", valid.join(", "));
        if let Some(closest) = crate::suggest::closest(key, valid.iter().copied()) {
            expected.push_str(&format!(" (did you mean '{closest}'?)"));
        }
        error = error.expected(expected);
        return error;
    }
    ReadError::new(
        file,
        Place::Line(line),
        format!("invalid manifest: {message}"),
    )
}

fn check_values(parsed: &ManifestFile) -> Result<(), ReadError> {
    parsed.length_unit()?;
    for (arm, robot) in [
        ("arm_x", &parsed.manifest.robots.arm_x),
        ("arm_y", &parsed.manifest.robots.arm_y),
    ] {
        if let Some(robot) = robot
            && !(robot.position.iter().all(|v| v.is_finite()) && robot.yaw_deg.is_finite())
        {
            return Err(ReadError::new(
                parsed.file.clone(),
                Place::Key(format!("[robots.{arm}]")),
                "the base pose is not finite",
            )
            .expected("finite numbers in metres and degrees"));
        }
    }
    Ok(())
}

fn line_of(text: &str, offset: usize) -> u64 {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&byte| byte == b'\n')
        .count() as u64
        + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_manifest_parses() {
        let text = r#"
[hands]
right = "RightHand"
left = "LeftHand"

[units]
length = "mm"

[objects]
ignore = ["wand"]
aliases = { obj_17 = "cup" }

[robots.arm_x]
position = [0.0, -0.4, 0.0]
yaw_deg = 90

[bvh]
joints = ["RightHand", "rightHand/INDEX_MCP"]

[analysis]
max_gap_s = 0.3
"#;
        let parsed = parse("s.toml", text).unwrap();
        let manifest = &parsed.manifest;
        assert_eq!(
            manifest.hands.right.as_ref().unwrap().get_ref(),
            "RightHand"
        );
        assert_eq!(
            parsed.line_of(&manifest.hands.left.as_ref().unwrap().span()),
            4
        );
        assert_eq!(parsed.length_unit().unwrap(), Some(LengthUnit::Millimetres));
        assert_eq!(manifest.objects.aliases["obj_17"].get_ref(), "cup");
        assert_eq!(manifest.robots.arm_x.as_ref().unwrap().yaw_deg, 90.0);
        assert_eq!(manifest.analysis.get("max_gap_s"), Some(0.3));
        let joints = parsed.bvh_joints();
        assert_eq!(joints[1].name, "rightHand/INDEX_MCP");
        assert_eq!(joints[1].line, 18);
        let error = parse("s.toml", "[bvh]\njoint = [\"R\"]\n").unwrap_err();
        assert_eq!(
            error.to_string(),
            "s.toml:2: unknown key 'joint' in [bvh]; expected one of joints (did you mean 'joints'?)"
        );
    }

    #[test]
    fn unknown_keys_suggest_the_closest() {
        let error = parse("s.toml", "[hands]\nrihgt = \"R\"\n").unwrap_err();
        assert_eq!(
            error.to_string(),
            "s.toml:2: unknown key 'rihgt' in [hands]; expected one of right, left (did you mean 'right'?)"
        );
        let error = parse("s.toml", "[hand]\nright = \"R\"\n").unwrap_err();
        assert_eq!(
            error.to_string(),
            "s.toml:1: unknown table 'hand'; expected one of hands, units, objects, bvh, robots, analysis, runtime (did you mean 'hands'?)"
        );
        let parsed = parse("s.toml", "[analysis]\nmax_gap = 1.0\n").unwrap();
        let error = parsed
            .check_parameter_keys("analysis", &parsed.manifest.analysis, &["max_gap_s"])
            .unwrap_err();
        assert!(
            error.to_string().contains("did you mean 'max_gap_s'?"),
            "{error}"
        );
    }

    #[test]
    fn bad_values_are_errors() {
        let error = parse("s.toml", "[units]\nlength = \"furlong\"\n").unwrap_err();
        assert_eq!(
            error.to_string(),
            "s.toml:2: [units] length: unknown unit 'furlong'; expected \"m\", \"dm\", \"cm\" or \"mm\""
        );
        let error = parse("s.toml", "[hands\n").unwrap_err();
        assert!(
            error.to_string().starts_with("s.toml:1: invalid manifest"),
            "{error}"
        );
    }
}
