//! The script of a demonstration: the scene (table, objects, where each hand grasps each
//! object) and one list of actions per hand.
//!
//! A script says *what* each hand does, in order; [`crate::sim`] turns it into motion with
//! randomised durations and positions and records the events (grasp, release, place, …) from
//! which the ground truth is derived. Hand 0 is the right hand, hand 1 the left; a mirrored
//! demonstration is the same script with the geometry reflected and the hands' names
//! swapped.

use crate::geometry::Pose;

/// Index of the right hand (its body and its action list).
pub const RIGHT: usize = 0;
/// Index of the left hand.
pub const LEFT: usize = 1;

/// An object of the scene.
#[derive(Debug, Clone)]
pub struct ObjectSpec {
    /// Entity name in the recording.
    pub name: String,
    /// Extents along the object's own x, y and z axes, metres. The object's frame is at its
    /// centre.
    pub size: [f64; 3],
    /// Pose at t = 0.
    pub pose: Pose,
    /// The object it stands on at t = 0, when that is another object (items on a tray).
    pub rests_on: Option<String>,
    /// Where each hand (right, left) holds it: the hand's pose in the object's frame.
    pub sites: [Pose; 2],
    /// Never moved by the script: a distractor.
    pub distractor: bool,
}

/// Where a carried object goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Standing on top of this object.
    On(String),
    /// Standing on the table at this (x, y).
    Table(f64, f64),
    /// Back where the object stood at t = 0.
    Home,
    /// Held still at this point in the air (x, y, height above the table).
    Air(f64, f64, f64),
}

/// A motion of an object held by both hands, done by both at once.
#[derive(Debug, Clone, PartialEq)]
pub enum Joint {
    /// Lift by a height in the range, metres.
    Lift(f64, f64),
    /// Carry to above the target.
    Carry(Target),
    /// Lower onto the target (a `place` event for each hand).
    Place(Target),
}

/// One action of one hand.
#[derive(Debug, Clone, PartialEq)]
pub enum Act {
    /// Stay still (holding whatever is held) for a time in the range, seconds.
    Pause(f64, f64),
    /// Mark this instant under a name the other hand can wait for.
    Signal(&'static str),
    /// Stay still until the other hand has given this signal.
    Wait(&'static str),
    /// Stay still until the other hand reaches the same barrier; both go on together.
    Barrier(&'static str),
    /// Move the free hand to this object's grasp site (via a pre-grasp pose; only the final
    /// approach when [`Act::PreReach`] already brought it there).
    Reach(String),
    /// Move the free hand to the pre-grasp pose of this object (a few centimetres above and
    /// behind its grasp site), where it can wait for the other hand before it closes in.
    PreReach(String),
    /// Close the hand on the object reached: the hold starts (`grasp` event).
    Grasp,
    /// Lift the held object by a height in the range, metres.
    Lift(f64, f64),
    /// Carry the held object to above the target.
    Carry(Target),
    /// Lower the held object onto the target (`place` event).
    Place(Target),
    /// Open the hand: the hold ends (`release` event).
    Release,
    /// Move the free hand up and back to its rest pose.
    Retreat,
    /// Pour the held bottle into this object: tilt over it, hold, tilt back (`pour` event).
    Pour(String),
    /// Stir in this object with the held spoon: in, circles, out (`stir` event).
    Stir(String),
    /// Wipe this object's top with the held sponge, back and forth (`wipe` event).
    Wipe(String),
    /// Drink from the held cup: to the mouth, tilt, back (`drink` event).
    Drink,
    /// Fit the held object to this one: to a pre-insertion pose, then along `insert` (in the
    /// other object's frame) to `relative` (the held object's final pose in its frame). At the
    /// end the two are one unity (`assemble` event).
    Assemble {
        /// The object it is fitted to.
        onto: String,
        /// The held object's final pose in the frame of `onto`.
        relative: Pose,
        /// Direction of the final insertion, in the frame of `onto` (unit vector).
        insert: [f64; 3],
    },
    /// A motion of the object both hands hold; both hands list it at the same point.
    Together(Joint),
    /// Benchmark scripts: stop this hand's list here if the deadline has passed.
    Checkpoint,
    /// Move the free hand onto the table beside this object, as far from its centre as a
    /// holding wrist is (15–20 cm), and leave it there, steadied by the table, without
    /// holding the object: near but not holding.
    RestBeside(String),
    /// Hold the object still in the air while the fingers shift and turn it in the hand for a
    /// time in the range, seconds: the wrist stays put (tremor only) and the object's pose in
    /// the hand's frame wanders (1–2.5 cm, 8–20°, 0.4–1.2 Hz; see [`crate::sim`]).
    InHand(f64, f64),
}

/// A whole demonstration script.
#[derive(Debug, Clone)]
pub struct Script {
    /// Height of the table top, metres.
    pub table_z: f64,
    /// Objects, in entity order.
    pub objects: Vec<ObjectSpec>,
    /// Rest poses of the hands (right, left).
    pub rest: [Pose; 2],
    /// The actions of each hand (right, left).
    pub hands: [Vec<Act>; 2],
    /// Benchmark scripts: the time after which a hand stops at its next checkpoint.
    pub deadline: Option<f64>,
    /// The recording's duration when it is fixed (benchmarks); otherwise the end of the
    /// script plus a short rest, rounded up to a whole second.
    pub duration: Option<f64>,
    /// A take cut mid-hold: where the recording starts and where it ends. `None` starts at
    /// t = 0 with both hands at rest, or ends after the script's rest.
    pub cut: [Option<Cut>; 2],
}

/// Where a take is cut: a drawn delay after a signal of either hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut {
    /// The signal.
    pub signal: &'static str,
    /// Range of the delay after it, seconds.
    pub delay: (f64, f64),
}

impl Script {
    /// Index of the object with this name.
    pub fn object(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|object| object.name == name)
    }
}
