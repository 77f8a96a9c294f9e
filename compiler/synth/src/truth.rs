//! Ground truth: the events of a demonstration and the coordination units derived from them.
//!
//! The one function that turns events into units is [`derive_units`]; its rules are the
//! truth rules of the book's chapter "Synthetic demonstrations":
//!
//! 1. A hand **holds** an object from its `grasp` to its `release`.
//! 2. What a hand **manipulates** is the unity of the object it holds: that object, every
//!    object standing on it (transitively: `place` on it followed by the release, or standing
//!    on it at t = 0), and every object `assemble`d with it. A hand holding a still object
//!    still manipulates it. A unity is named by its members joined by `+` in alphabetical
//!    order.
//! 3. An object **interacts** with another from its `approach` event (the centres come within
//!    [`crate::sim::APPROACH_DISTANCE_M`], or an interaction action — pour, stir, wipe,
//!    assemble — starts, whichever is first) until its `leave` event or its release.
//! 4. Mode: `idle` when no hand manipulates; `one_arm` when exactly one does; both do:
//!    `synchronous` when their unities share an object; else `sequential` when an object of
//!    one hand's unity interacts with an object of the other's (dominant: the unity of the
//!    moving object, reference: the other); else `uncoordinated`.
//! 5. Units are the maximal runs of equal (mode, right, left, dominant, reference); they tile
//!    `[0, duration]`.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

/// A coordination mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// No hand manipulates anything.
    Idle,
    /// Exactly one hand manipulates.
    OneArm,
    /// Both hands manipulate unrelated objects.
    Uncoordinated,
    /// Both hands manipulate the same object or unity.
    Synchronous,
    /// One hand's object interacts with the other hand's.
    Sequential,
}

impl Mode {
    /// The name used in files and text.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Idle => "idle",
            Mode::OneArm => "one_arm",
            Mode::Uncoordinated => "uncoordinated",
            Mode::Synchronous => "synchronous",
            Mode::Sequential => "sequential",
        }
    }

    /// Every mode, in the order of the book's table.
    pub const ALL: [Mode; 5] = [
        Mode::Idle,
        Mode::OneArm,
        Mode::Uncoordinated,
        Mode::Synchronous,
        Mode::Sequential,
    ];
}

/// A hand, as truth files name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The right hand.
    Right,
    /// The left hand.
    Left,
}

impl Side {
    /// `right` or `left`.
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }

    /// The other hand.
    pub fn other(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }
}

/// One interaction unit: a time span with one coordination mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// The coordination mode.
    pub mode: Mode,
    /// What the right hand manipulates (an object or a unity `a+b`).
    pub right: Option<String>,
    /// What the left hand manipulates.
    pub left: Option<String>,
    /// Sequential units: the dominant (moving) object or unity.
    pub dominant: Option<String>,
    /// Sequential units: the reference object or unity.
    pub reference: Option<String>,
}

/// One event of the demonstration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Seconds.
    pub time: f64,
    /// `grasp`, `release`, `place`, `approach`, `leave`, `pour`, `stir`, `wipe`, `drink` or
    /// `assemble`.
    pub kind: String,
    /// The hand.
    pub hand: Option<Side>,
    /// The object.
    pub object: String,
    /// The other object (`place`: what it stands on, `table` for the table).
    pub on: Option<String>,
}

/// The entity names of the hands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandNames {
    /// The right hand's entity.
    pub right: String,
    /// The left hand's entity.
    pub left: String,
}

/// A `<stem>.truth.json` file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Scenario name.
    pub scenario: String,
    /// Frame rate of the recording.
    pub rate_hz: f64,
    /// Noise profile.
    pub noise: String,
    /// Entity names of the hands.
    pub hands: HandNames,
    /// Units tiling `[0, duration]`.
    pub units: Vec<Unit>,
    /// Events, in time order.
    pub events: Vec<Event>,
    /// Each object's true pose at the end: `[x, y, z, qx, qy, qz, qw]`.
    pub final_poses: BTreeMap<String, [f64; 7]>,
}

/// Derives the units from the events (the truth rules in the module documentation).
///
/// `initial` lists the objects that stand on another object at t = 0 (`(object, support)`);
/// `events` need not be sorted. Units tile `[0, duration]` exactly.
pub fn derive_units(duration: f64, initial: &[(String, String)], events: &[Event]) -> Vec<Unit> {
    let mut events: Vec<&Event> = events.iter().collect();
    events.sort_by(|a, b| a.time.total_cmp(&b.time));
    let mut held: BTreeMap<Side, String> = BTreeMap::new();
    let mut rests: BTreeMap<String, String> = initial.iter().cloned().collect();
    let mut placed: BTreeMap<String, String> = BTreeMap::new();
    let mut assembled: BTreeSet<(String, String)> = BTreeSet::new();
    let mut interacting: BTreeSet<(String, String)> = BTreeSet::new();

    let mut units: Vec<Unit> = Vec::new();
    let mut start = 0.0;
    let mut next = 0;
    while start < duration {
        // Apply every event at or before the start of this span.
        while next < events.len() && events[next].time <= start {
            let event = events[next];
            let object = event.object.clone();
            match (event.kind.as_str(), event.hand) {
                ("grasp", Some(hand)) => {
                    rests.remove(&object);
                    held.insert(hand, object);
                }
                ("release", Some(hand)) => {
                    held.remove(&hand);
                    if let Some(support) = placed.remove(&object) {
                        rests.insert(object.clone(), support);
                    }
                    interacting.retain(|(dominant, _)| *dominant != object);
                }
                ("place", _) => {
                    if let Some(on) = &event.on {
                        placed.insert(object, on.clone());
                    }
                }
                ("assemble", _) => {
                    if let Some(on) = &event.on {
                        assembled.insert((object, on.clone()));
                    }
                }
                ("approach", _) => {
                    if let Some(on) = &event.on {
                        interacting.insert((object, on.clone()));
                    }
                }
                ("leave", _) => {
                    if let Some(on) = &event.on {
                        interacting.remove(&(object, on.clone()));
                    }
                }
                _ => {}
            }
            next += 1;
        }
        let end = events
            .get(next)
            .map_or(duration, |event| event.time.min(duration));
        let unit = classify(start, end, &held, &rests, &assembled, &interacting);
        match units.last_mut() {
            Some(last) if same_label(last, &unit) => last.end = end,
            _ => units.push(unit),
        }
        start = end;
    }
    if units.is_empty() {
        units.push(classify(
            0.0,
            duration,
            &held,
            &rests,
            &assembled,
            &interacting,
        ));
    }
    units
}

fn same_label(a: &Unit, b: &Unit) -> bool {
    a.mode == b.mode
        && a.right == b.right
        && a.left == b.left
        && a.dominant == b.dominant
        && a.reference == b.reference
}

/// The unity of `object`: it, what stands on it (transitively), and what is assembled with it.
fn unity(
    object: &str,
    rests: &BTreeMap<String, String>,
    assembled: &BTreeSet<(String, String)>,
) -> BTreeSet<String> {
    let mut members = BTreeSet::from([object.to_owned()]);
    loop {
        let mut grown = members.clone();
        for (rider, support) in rests {
            if members.contains(support) {
                grown.insert(rider.clone());
            }
        }
        for (a, b) in assembled {
            if members.contains(a) || members.contains(b) {
                grown.insert(a.clone());
                grown.insert(b.clone());
            }
        }
        if grown.len() == members.len() {
            return members;
        }
        members = grown;
    }
}

/// A unity's name: its members joined by `+` in alphabetical order.
pub fn unity_name(members: &BTreeSet<String>) -> String {
    members.iter().cloned().collect::<Vec<_>>().join("+")
}

fn classify(
    start: f64,
    end: f64,
    held: &BTreeMap<Side, String>,
    rests: &BTreeMap<String, String>,
    assembled: &BTreeSet<(String, String)>,
    interacting: &BTreeSet<(String, String)>,
) -> Unit {
    let right = held.get(&Side::Right).map(|o| unity(o, rests, assembled));
    let left = held.get(&Side::Left).map(|o| unity(o, rests, assembled));
    let mut unit = Unit {
        start,
        end,
        mode: Mode::Idle,
        right: right.as_ref().map(unity_name),
        left: left.as_ref().map(unity_name),
        dominant: None,
        reference: None,
    };
    match (&right, &left) {
        (None, None) => {}
        (Some(_), None) | (None, Some(_)) => unit.mode = Mode::OneArm,
        (Some(r), Some(l)) if !r.is_disjoint(l) => {
            let both: BTreeSet<String> = r.union(l).cloned().collect();
            unit.mode = Mode::Synchronous;
            unit.right = Some(unity_name(&both));
            unit.left = unit.right.clone();
        }
        (Some(r), Some(l)) => {
            let found = interacting.iter().find_map(|(x, y)| {
                if r.contains(x) && l.contains(y) {
                    Some((r, l))
                } else if l.contains(x) && r.contains(y) {
                    Some((l, r))
                } else {
                    None
                }
            });
            match found {
                Some((dominant, reference)) => {
                    unit.mode = Mode::Sequential;
                    unit.dominant = Some(unity_name(dominant));
                    unit.reference = Some(unity_name(reference));
                }
                None => unit.mode = Mode::Uncoordinated,
            }
        }
    }
    unit
}

/// The collapsed mode sequence: idle units dropped, then adjacent units merged when they have
/// the same mode and (for `one_arm`) the same active hand.
pub fn collapsed(units: &[Unit]) -> Vec<Mode> {
    let mut out: Vec<(Mode, Option<Side>)> = Vec::new();
    for unit in units {
        if unit.mode == Mode::Idle {
            continue;
        }
        let hand = match unit.mode {
            Mode::OneArm if unit.right.is_some() => Some(Side::Right),
            Mode::OneArm => Some(Side::Left),
            Mode::Idle | Mode::Uncoordinated | Mode::Synchronous | Mode::Sequential => None,
        };
        if out.last() != Some(&(unit.mode, hand)) {
            out.push((unit.mode, hand));
        }
    }
    out.into_iter().map(|(mode, _)| mode).collect()
}

/// Rounds to `digits` decimals, without a negative zero.
pub fn round(value: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits);
    let rounded = (value * scale).round() / scale;
    if rounded == 0.0 { 0.0 } else { rounded }
}

impl Truth {
    /// The truth file's text: one unit, event or final pose per line, keys in schema order.
    pub fn to_json(&self) -> String {
        let line = |value: &dyn erased::Json| value.json();
        let mut out = String::new();
        let _ = write!(
            out,
            "{{\"scenario\":{},\"rate_hz\":{},\"noise\":{},\"hands\":{},\n \"units\":[",
            line(&self.scenario),
            line(&self.rate_hz),
            line(&self.noise),
            line(&self.hands),
        );
        for (index, unit) in self.units.iter().enumerate() {
            let separator = if index == 0 { "" } else { "," };
            let _ = write!(out, "{separator}\n  {}", line(unit));
        }
        out.push_str("],\n \"events\":[");
        for (index, event) in self.events.iter().enumerate() {
            let separator = if index == 0 { "" } else { "," };
            let _ = write!(out, "{separator}\n  {}", line(event));
        }
        out.push_str("],\n \"final_poses\":{");
        for (index, (name, pose)) in self.final_poses.iter().enumerate() {
            let separator = if index == 0 { "" } else { "," };
            let _ = write!(out, "{separator}\n  {}:{}", line(name), line(pose));
        }
        out.push_str("}}\n");
        out
    }
}

mod erased {
    /// Anything serde can write as one line of JSON.
    pub trait Json {
        fn json(&self) -> String;
    }

    impl<T: serde::Serialize> Json for T {
        fn json(&self) -> String {
            serde_json::to_string(self).unwrap_or_else(|_| "null".into())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(time: f64, kind: &str, hand: Option<Side>, object: &str, on: Option<&str>) -> Event {
        Event {
            time,
            kind: kind.into(),
            hand,
            object: object.into(),
            on: on.map(str::to_owned),
        }
    }

    #[test]
    fn a_cover_put_on_a_held_pan_is_sequential_until_its_release() {
        let r = Some(Side::Right);
        let l = Some(Side::Left);
        let events = [
            event(1.0, "grasp", l, "pan", None),
            event(2.0, "place", l, "pan", Some("cooker")),
            event(3.0, "grasp", r, "cover", None),
            event(4.0, "approach", r, "cover", Some("pan")),
            event(5.0, "place", r, "cover", Some("pan")),
            event(5.2, "release", r, "cover", None),
            event(6.0, "release", l, "pan", None),
        ];
        let units = derive_units(7.0, &[], &events);
        let modes: Vec<Mode> = units.iter().map(|u| u.mode).collect();
        assert_eq!(
            modes,
            [
                Mode::Idle,
                Mode::OneArm,
                Mode::Uncoordinated,
                Mode::Sequential,
                Mode::OneArm,
                Mode::Idle
            ]
        );
        assert_eq!(units[3].dominant.as_deref(), Some("cover"));
        assert_eq!(units[3].reference.as_deref(), Some("pan"));
        assert_eq!(units[4].left.as_deref(), Some("cover+pan"));
        assert_eq!(units[0].start, 0.0);
        assert_eq!(units.last().map(|u| u.end), Some(7.0));
        for pair in units.windows(2) {
            assert_eq!(pair[0].end, pair[1].start);
        }
        assert_eq!(
            collapsed(&units),
            [
                Mode::OneArm,
                Mode::Uncoordinated,
                Mode::Sequential,
                Mode::OneArm
            ]
        );
    }

    #[test]
    fn riders_and_assemblies_make_unities() {
        let r = Some(Side::Right);
        let l = Some(Side::Left);
        let initial = [("mug".to_owned(), "tray".to_owned())];
        let events = [
            event(0.5, "grasp", r, "tray", None),
            event(1.0, "grasp", l, "joint", None),
            event(1.5, "release", r, "tray", None),
            event(2.0, "grasp", r, "profile", None),
            event(3.0, "assemble", r, "profile", Some("joint")),
        ];
        let units = derive_units(4.0, &initial, &events);
        assert_eq!(units[1].right.as_deref(), Some("mug+tray"));
        let last = units.last().cloned().unwrap_or_else(|| unreachable!());
        assert_eq!(last.mode, Mode::Synchronous);
        assert_eq!(last.right.as_deref(), Some("joint+profile"));
    }
}
