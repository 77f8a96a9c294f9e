//! The timeline: a demonstration's Interaction Units and primitives with times in seconds and
//! objects by name, as `duet compile --emit timeline` writes it, `duet score` and the
//! evaluation read it, and the truth files share its units ([`Unit`]).
//!
//! Numbers are rounded to a micrometre and a microsecond ([`fixed`]), so the same
//! demonstration gives the same bytes. The JSON spelling of each field is the serde derive's:
//! modes and sides in `snake_case`, arms as `arm_x` / `arm_y`.

use serde::{Deserialize, Serialize};

use crate::coordination::{Action, Arm, Coordination, InteractionUnit, Mode, Primitive};
use crate::recording::Pose;
use crate::sampled::SampledRecording;
use crate::scene::{Node, SceneGraphs, Side};

/// Rounds to `digits` decimals, without a negative zero.
pub fn round(value: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits);
    let rounded = (value * scale).round() / scale;
    if rounded == 0.0 { 0.0 } else { rounded }
}

/// A number as the timeline and scene files write it: six decimals (µm, µs, µbit).
pub fn fixed(value: f64) -> f64 {
    round(value, 6)
}

/// A pose as the timeline and scene files write it: `[x, y, z, qx, qy, qz, qw]` (metres, unit
/// quaternion), [`fixed`].
pub fn pose_array(pose: &Pose) -> [f64; 7] {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion().coords;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w].map(fixed)
}

/// Something of each hand.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Hands<T> {
    /// The right hand's.
    pub right: T,
    /// The left hand's.
    pub left: T,
}

/// One unit as files write it: a time span with one coordination mode and what each hand
/// manipulates, by name (an object, or a unity `a+b`). The truth files' units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// The coordination mode.
    pub mode: Mode,
    /// What the right hand manipulates.
    pub right: Option<String>,
    /// What the left hand manipulates.
    pub left: Option<String>,
    /// Sequential units: the dominant (moving) object or unity.
    pub dominant: Option<String>,
    /// Sequential units: the reference object or unity.
    pub reference: Option<String>,
}

/// One unit of the compiler's timeline: the [`Unit`] and the hand an object passes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimelineUnit {
    /// Times, mode and objects.
    #[serde(flatten)]
    pub unit: Unit,
    /// A synchronous unit in which an object passes from this hand to the other.
    pub handover_from: Option<Side>,
}

/// A primitive's action as the timeline names it (a motion pattern without its pattern).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionName {
    /// [`Action::Move`].
    Move,
    /// [`Action::Place`].
    Place,
    /// [`Action::Grasp`].
    Grasp,
    /// [`Action::Release`].
    Release,
    /// [`Action::KeepGrasp`].
    KeepGrasp,
    /// [`Action::MotionPattern`].
    MotionPattern,
}

impl From<Action> for ActionName {
    fn from(action: Action) -> ActionName {
        match action {
            Action::Move => ActionName::Move,
            Action::Place => ActionName::Place,
            Action::Grasp => ActionName::Grasp,
            Action::Release => ActionName::Release,
            Action::KeepGrasp => ActionName::KeepGrasp,
            Action::MotionPattern(_) => ActionName::MotionPattern,
        }
    }
}

/// One primitive ψ = {c, a, θ, m} of the compiler's timeline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimelinePrimitive {
    /// Index of the unit whose start the action brings about.
    pub unit: usize,
    /// When the demonstration did it, seconds.
    pub time: f64,
    /// Coordination mode of that unit (c).
    pub mode: Mode,
    /// The action (a).
    pub action: ActionName,
    /// The demonstrator's hand that did it (m).
    pub hand: Side,
    /// The arm that will do it; `None` when neither arm reaches.
    #[serde(with = "arm_name")]
    pub arm: Option<Arm>,
    /// The object acted on.
    pub object: String,
    /// For a move of a held object: where it goes.
    pub target: Option<String>,
    /// θ: x, y, z (m), qx, qy, qz, qw.
    pub pose: [f64; 7],
}

/// A `duet compile --emit timeline` file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timeline {
    /// The recording, as the user named it.
    pub source: String,
    /// Duration of the clock, seconds.
    pub duration_s: f64,
    /// The entity names of the hands the recording has.
    pub hands: Hands<Option<String>>,
    /// The units, in time order; they tile the recording.
    pub units: Vec<TimelineUnit>,
    /// The primitives, in time order.
    pub primitives: Vec<TimelinePrimitive>,
    /// Every stretch in which an object is in the air, by object then time, with the parts no
    /// hand holds (none when the analysis kept every hold). Absent in older files.
    #[serde(default)]
    pub airborne: Vec<TimelineAirborne>,
}

/// A stretch in which an object is in the air ([`crate::scene::Airborne`]), in seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimelineAirborne {
    /// The object.
    pub object: String,
    /// When it leaves its support (s).
    pub start: f64,
    /// When it rests again, or the recording ends (s).
    pub end: f64,
    /// The stretches [start, end] (s) in which no hand holds it and it is not falling.
    pub unheld: Vec<[f64; 2]>,
}

/// The time of frame `frame` as the timeline writes it (frames past the end at the last one).
fn frame_time(frame: usize, sampled: &SampledRecording) -> f64 {
    let last = sampled.clock.frames.saturating_sub(1);
    fixed(sampled.clock.time(frame.min(last)))
}

impl TimelineUnit {
    /// `unit` with its frames as times and its nodes by name.
    pub fn new(
        unit: &InteractionUnit,
        scene: &SceneGraphs,
        sampled: &SampledRecording,
    ) -> TimelineUnit {
        let name = |node: Option<Node>| node.map(|node| scene.node_name(node, sampled));
        TimelineUnit {
            unit: Unit {
                start: frame_time(unit.start, sampled),
                end: frame_time(unit.end, sampled),
                mode: unit.mode,
                right: name(unit.right),
                left: name(unit.left),
                dominant: name(unit.dominant),
                reference: name(unit.reference),
            },
            handover_from: unit.handover_from,
        }
    }
}

impl TimelinePrimitive {
    /// `primitive` with its frame as a time and its nodes by name.
    pub fn new(
        primitive: &Primitive,
        scene: &SceneGraphs,
        sampled: &SampledRecording,
    ) -> TimelinePrimitive {
        TimelinePrimitive {
            unit: primitive.unit,
            time: frame_time(primitive.frame, sampled),
            mode: primitive.mode,
            action: primitive.action.into(),
            hand: primitive.hand,
            arm: primitive.arm,
            object: scene.node_name(primitive.object, sampled),
            target: primitive
                .target
                .map(|target| scene.node_name(target, sampled)),
            pose: pose_array(&primitive.pose),
        }
    }
}

impl Timeline {
    /// The timeline of a demonstration's units and primitives.
    pub fn new(
        source: &str,
        coordination: &Coordination,
        scene: &SceneGraphs,
        sampled: &SampledRecording,
    ) -> Timeline {
        let hand = |side: Side| scene.hand_name(side, sampled).map(str::to_owned);
        Timeline {
            source: source.to_owned(),
            duration_s: fixed(sampled.duration_s()),
            hands: Hands {
                right: hand(Side::Right),
                left: hand(Side::Left),
            },
            units: coordination
                .units
                .iter()
                .map(|unit| TimelineUnit::new(unit, scene, sampled))
                .collect(),
            primitives: coordination
                .primitives
                .iter()
                .map(|primitive| TimelinePrimitive::new(primitive, scene, sampled))
                .collect(),
            airborne: scene
                .airborne
                .iter()
                .map(|airborne| TimelineAirborne {
                    object: sampled.entity_name(airborne.object).to_owned(),
                    start: frame_time(airborne.start, sampled),
                    end: frame_time(airborne.end, sampled),
                    unheld: airborne
                        .unheld
                        .iter()
                        .map(|&(start, end)| [frame_time(start, sampled), frame_time(end, sampled)])
                        .collect(),
                })
                .collect(),
        }
    }

    /// The file's text: pretty-printed JSON, keys in the order of the fields, a final newline.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }
}

/// `Option<Arm>` as its name (`arm_x`, `arm_y`) or `null`.
mod arm_name {
    use serde::{Deserialize, Deserializer, Serializer};

    use crate::coordination::Arm;

    pub fn serialize<S: Serializer>(arm: &Option<Arm>, serializer: S) -> Result<S::Ok, S::Error> {
        match arm {
            Some(arm) => serializer.serialize_some(arm.as_str()),
            None => serializer.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<Arm>, D::Error> {
        let Some(name) = Option::<String>::deserialize(deserializer)? else {
            return Ok(None);
        };
        Arm::parse(&name).map(Some).ok_or_else(|| {
            serde::de::Error::invalid_value(serde::de::Unexpected::Str(&name), &"arm_x or arm_y")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timeline() -> Timeline {
        Timeline {
            source: "demo.csv".into(),
            duration_s: 2.5,
            hands: Hands {
                right: Some("right_hand".into()),
                left: None,
            },
            units: vec![
                TimelineUnit {
                    unit: Unit {
                        start: 0.0,
                        end: 1.0,
                        mode: Mode::Idle,
                        right: None,
                        left: None,
                        dominant: None,
                        reference: None,
                    },
                    handover_from: None,
                },
                TimelineUnit {
                    unit: Unit {
                        start: 1.0,
                        end: 2.5,
                        mode: Mode::OneArm,
                        right: Some("cover+pan".into()),
                        left: None,
                        dominant: None,
                        reference: None,
                    },
                    handover_from: Some(Side::Right),
                },
            ],
            primitives: vec![TimelinePrimitive {
                unit: 1,
                time: 1.0,
                mode: Mode::OneArm,
                action: ActionName::KeepGrasp,
                hand: Side::Right,
                arm: Some(Arm::Y),
                object: "pan".into(),
                target: None,
                pose: [0.1, 0.0, -0.25, 0.0, 0.0, 0.0, 1.0],
            }],
            airborne: vec![TimelineAirborne {
                object: "pan".into(),
                start: 1.2,
                end: 2.5,
                unheld: vec![[2.1, 2.5]],
            }],
        }
    }

    #[test]
    fn a_timeline_reads_back_as_it_was_written() {
        let written = timeline();
        let text = written.to_json();
        let read: Timeline = serde_json::from_str(&text).unwrap();
        assert_eq!(read, written);
        assert_eq!(read.to_json(), text);
    }

    #[test]
    fn names_are_spelt_as_the_ir_spells_them() {
        let text = timeline().to_json();
        for spelling in [
            "\"mode\": \"one_arm\"",
            "\"handover_from\": \"right\"",
            "\"action\": \"keep_grasp\"",
            "\"hand\": \"right\"",
            "\"arm\": \"arm_y\"",
            "\"left\": null",
        ] {
            assert!(text.contains(spelling), "{spelling} in {text}");
        }
        for action in [
            Action::Move,
            Action::Place,
            Action::Grasp,
            Action::Release,
            Action::KeepGrasp,
            Action::MotionPattern(crate::Pattern::Stir),
        ] {
            let name = serde_json::to_string(&ActionName::from(action)).unwrap();
            assert_eq!(name, format!("\"{}\"", action.as_str()));
        }
        for mode in Mode::ALL {
            let name = serde_json::to_string(&mode).unwrap();
            assert_eq!(name, format!("\"{}\"", mode.as_str()));
        }
    }

    #[test]
    fn rounding_drops_negative_zero_and_keeps_six_decimals() {
        assert_eq!(fixed(-1e-9).to_string(), "0");
        assert_eq!(fixed(0.123_456_789), 0.123_457);
        assert_eq!(round(2.345_67, 2), 2.35);
    }

    #[test]
    fn an_unknown_arm_is_refused() {
        let text = timeline().to_json().replace("arm_y", "arm_z");
        let error = serde_json::from_str::<Timeline>(&text).unwrap_err();
        assert!(error.to_string().contains("arm_x or arm_y"), "{error}");
    }
}
