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
//!
//! The truth file's types are the IR's ([`duet_ir::truth`], with the timeline's units and the
//! IR's modes and sides), re-exported here.

use std::collections::{BTreeMap, BTreeSet};

pub use duet_ir::timeline::{Hands, Unit, round};
pub use duet_ir::truth::{Event, Truth};
pub use duet_ir::{Mode, Side};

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

/// A unity's name (the IR's one spelling of it).
fn unity_name(members: &BTreeSet<String>) -> String {
    duet_ir::unity_name(members.iter().map(String::as_str))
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
