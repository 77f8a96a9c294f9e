//! Applies the scene manifest and the command-line overrides to a recording: which entities
//! are the hands, which are ignored, and what they are called.
//!
//! Without a manifest the hands are recognised by common names (right_hand/left_hand,
//! RightHand/LeftHand, hand_r/hand_l, Right/Left, in any case), and the choice is reported.

use duet_ir::{Recording, Role};

use crate::manifest::ManifestFile;
use crate::{Place, ReadError};

/// Hand names given on the command line (`--right-hand`, `--left-hand`); they win over the
/// manifest.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct HandOverrides {
    /// The right hand's entity name.
    pub right: Option<String>,
    /// The left hand's entity name.
    pub left: Option<String>,
}

/// How a hand was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HandChoice {
    /// Named on the command line.
    CommandLine(String),
    /// Named in the manifest.
    Manifest(String),
    /// Recognised by its name.
    Recognised(String),
    /// Not found.
    Missing,
}

impl HandChoice {
    /// The entity chosen, if any.
    pub fn name(&self) -> Option<&str> {
        match self {
            HandChoice::CommandLine(name)
            | HandChoice::Manifest(name)
            | HandChoice::Recognised(name) => Some(name),
            HandChoice::Missing => None,
        }
    }

    /// How it was chosen, for `inspect`.
    pub fn describe(&self) -> String {
        match self {
            HandChoice::CommandLine(name) => format!("'{name}' (from the command line)"),
            HandChoice::Manifest(name) => format!("'{name}' (from the manifest)"),
            HandChoice::Recognised(name) => format!("'{name}' (recognised by its name)"),
            HandChoice::Missing => "none found".to_owned(),
        }
    }
}

/// What applying the scene did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneReport {
    /// How the right hand was found.
    pub right: HandChoice,
    /// How the left hand was found.
    pub left: HandChoice,
    /// Entities removed because the manifest ignores them.
    pub ignored: Vec<String>,
}

/// Normalised spellings that name a right hand or a left hand.
const RIGHT_NAMES: &[&str] = &["righthand", "handright", "handr", "rhand", "right"];
const LEFT_NAMES: &[&str] = &["lefthand", "handleft", "handl", "lhand", "left"];

/// Applies `manifest` (if any) and `overrides` to `recording`: drops ignored entities, renames
/// aliases, and sets the roles of the hands. Warns (in the recording) when a hand is missing.
pub fn apply(
    recording: &mut Recording,
    recording_file: &str,
    manifest: Option<&ManifestFile>,
    overrides: &HandOverrides,
) -> Result<SceneReport, ReadError> {
    let mut ignored = Vec::new();
    if let Some(manifest) = manifest {
        for name in &manifest.manifest.objects.ignore {
            let index = find(
                recording,
                manifest,
                name.get_ref(),
                &name.span(),
                "[objects] ignore",
            )?;
            ignored.push(recording.entities[index].source_name.clone());
            recording.entities.remove(index);
            recording.tracks.remove(index);
        }
        for (source, alias) in &manifest.manifest.objects.aliases {
            let index = find(
                recording,
                manifest,
                source,
                &alias.span(),
                "[objects] aliases",
            )?;
            if let Some(other) = recording
                .entities
                .iter()
                .position(|entity| entity.name == *alias.get_ref())
                && other != index
            {
                return Err(manifest.error_at(
                    &alias.span(),
                    format!(
                        "[objects] aliases: '{}' is already the name of another entity",
                        alias.get_ref()
                    ),
                ));
            }
            recording.entities[index].name = alias.get_ref().clone();
        }
    }

    let right = choose_hand(
        recording,
        recording_file,
        manifest,
        overrides.right.as_deref(),
        Hand::Right,
    )?;
    let left = choose_hand(
        recording,
        recording_file,
        manifest,
        overrides.left.as_deref(),
        Hand::Left,
    )?;
    if let (Some(r), Some(l)) = (right.name(), left.name())
        && r == l
    {
        return Err(ReadError::new(
            recording_file,
            Place::Entity {
                name: r.to_owned(),
                time_s: None,
            },
            "is named as both the right and the left hand",
        )
        .expected("two different entities"));
    }
    for entity in &mut recording.entities {
        entity.role = Role::Object;
    }
    for (choice, role) in [(&right, Role::RightHand), (&left, Role::LeftHand)] {
        match choice.name().and_then(|name| recording.entity_named(name)) {
            Some(id) => recording.entities[id.index()].role = role,
            None => recording.warnings.push(duet_ir::Diagnostic::warning(
                duet_ir::Code::HandNotFound,
                format!(
                    "no {} found; name it with --{}-hand or in the manifest's [hands] table",
                    role.as_str().replace('_', " "),
                    if role == Role::RightHand {
                        "right"
                    } else {
                        "left"
                    },
                ),
            )),
        }
    }
    Ok(SceneReport {
        right,
        left,
        ignored,
    })
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Hand {
    Right,
    Left,
}

fn choose_hand(
    recording: &Recording,
    recording_file: &str,
    manifest: Option<&ManifestFile>,
    flag: Option<&str>,
    hand: Hand,
) -> Result<HandChoice, ReadError> {
    if let Some(name) = flag {
        let Some(id) = recording.entity_named(name) else {
            return Err(unknown_entity(
                recording,
                recording_file,
                Place::File,
                name,
                if hand == Hand::Right {
                    "--right-hand"
                } else {
                    "--left-hand"
                },
            ));
        };
        return Ok(HandChoice::CommandLine(
            recording.entities[id.index()].name.clone(),
        ));
    }
    if let Some(manifest) = manifest {
        let named = match hand {
            Hand::Right => &manifest.manifest.hands.right,
            Hand::Left => &manifest.manifest.hands.left,
        };
        if let Some(name) = named {
            let key = if hand == Hand::Right {
                "[hands] right"
            } else {
                "[hands] left"
            };
            let index = find(recording, manifest, name.get_ref(), &name.span(), key)?;
            return Ok(HandChoice::Manifest(recording.entities[index].name.clone()));
        }
    }
    let patterns = if hand == Hand::Right {
        RIGHT_NAMES
    } else {
        LEFT_NAMES
    };
    // The most specific spelling wins: "right_hand" over a bare "Right".
    for pattern in patterns {
        if let Some(entity) = recording
            .entities
            .iter()
            .find(|entity| normalise(&entity.source_name) == *pattern)
        {
            return Ok(HandChoice::Recognised(entity.name.clone()));
        }
    }
    Ok(HandChoice::Missing)
}

fn normalise(name: &str) -> String {
    name.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

fn find(
    recording: &Recording,
    manifest: &ManifestFile,
    name: &str,
    span: &std::ops::Range<usize>,
    key: &str,
) -> Result<usize, ReadError> {
    recording
        .entity_named(name)
        .map(|id| id.index())
        .ok_or_else(|| {
            unknown_entity(
                recording,
                &manifest.file,
                Place::Line(manifest.line_of(span)),
                name,
                key,
            )
        })
}

fn unknown_entity(
    recording: &Recording,
    file: &str,
    place: Place,
    name: &str,
    key: &str,
) -> ReadError {
    let names: Vec<&str> = recording
        .entities
        .iter()
        .map(|entity| entity.source_name.as_str())
        .collect();
    let closest = crate::suggest::ranked(name, names.iter().copied(), 3);
    let expected = if closest.is_empty() {
        "an entity of the recording (it has none)".to_owned()
    } else {
        format!(
            "an entity of the recording; the closest are {}",
            quoted_list(&closest)
        )
    };
    ReadError::new(
        file,
        place,
        format!("{key}: '{name}' is not an entity of the recording"),
    )
    .expected(expected)
}

fn quoted_list(names: &[&str]) -> String {
    names
        .iter()
        .map(|name| format!("'{name}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest;
    use duet_ir::{RecordingBuilder, SourceFormat, TimeSource};
    use nalgebra::Isometry3;

    fn recording(names: &[&str]) -> Recording {
        let mut builder = RecordingBuilder::new();
        for name in names {
            let id = builder.entity(name);
            builder.push(id, 0.0, Isometry3::identity());
        }
        builder
            .finish(
                SourceFormat::Csv,
                "world".into(),
                TimeSource::TimeColumn,
                None,
            )
            .unwrap()
    }

    #[test]
    fn hands_are_recognised_by_common_names() {
        for (right, left) in [
            ("right_hand", "left_hand"),
            ("RightHand", "LeftHand"),
            ("hand_r", "hand_l"),
            ("Right", "LEFT"),
        ] {
            let mut rec = recording(&[right, "cup", left]);
            let report = apply(&mut rec, "r.csv", None, &HandOverrides::default()).unwrap();
            assert_eq!(report.right, HandChoice::Recognised(right.into()));
            assert_eq!(report.left, HandChoice::Recognised(left.into()));
            assert_eq!(rec.entities[0].role, Role::RightHand);
            assert_eq!(rec.entities[2].role, Role::LeftHand);
            assert!(rec.warnings.is_empty());
        }
    }

    #[test]
    fn one_missing_hand_is_a_warning() {
        let mut rec = recording(&["right_hand", "cup"]);
        let report = apply(&mut rec, "r.csv", None, &HandOverrides::default()).unwrap();
        assert_eq!(report.left, HandChoice::Missing);
        assert_eq!(rec.warnings.len(), 1);
        assert!(rec.warnings[0].message.contains("no left hand found"));
    }

    #[test]
    fn manifest_names_ignores_and_aliases() {
        let text = "[hands]\nright = \"tracker_3\"\nleft = \"tracker_1\"\n[objects]\nignore = [\"wand\"]\naliases = { obj_9 = \"cup\" }\n";
        let manifest = manifest::parse("s.toml", text).unwrap();
        let mut rec = recording(&["tracker_1", "tracker_3", "wand", "obj_9"]);
        let report = apply(
            &mut rec,
            "r.csv",
            Some(&manifest),
            &HandOverrides::default(),
        )
        .unwrap();
        assert_eq!(report.right, HandChoice::Manifest("tracker_3".into()));
        assert_eq!(report.ignored, vec!["wand".to_owned()]);
        assert_eq!(rec.entities.len(), 3);
        assert_eq!(rec.entities[2].name, "cup");
        assert_eq!(rec.entities[2].source_name, "obj_9");
    }

    #[test]
    fn a_manifest_name_not_in_the_recording_suggests_the_closest() {
        let manifest = manifest::parse("s.toml", "[hands]\nright = \"RightHnad\"\n").unwrap();
        let mut rec = recording(&["RightHand", "LeftHand", "cup"]);
        let error = apply(
            &mut rec,
            "r.csv",
            Some(&manifest),
            &HandOverrides::default(),
        )
        .unwrap_err();
        assert_eq!(
            error.to_string(),
            "s.toml:2: [hands] right: 'RightHnad' is not an entity of the recording; expected an entity of the recording; the closest are 'RightHand', 'LeftHand', 'cup'"
        );
    }

    #[test]
    fn command_line_wins() {
        let manifest = manifest::parse("s.toml", "[hands]\nright = \"a\"\n").unwrap();
        let mut rec = recording(&["a", "b"]);
        let overrides = HandOverrides {
            right: Some("b".into()),
            left: Some("a".into()),
        };
        let report = apply(&mut rec, "r.csv", Some(&manifest), &overrides).unwrap();
        assert_eq!(report.right, HandChoice::CommandLine("b".into()));
        assert_eq!(rec.entities[1].role, Role::RightHand);
    }
}
