//! The coordination IR: the demonstration cut into Interaction Units, each with the
//! coordination mode of the two hands (the paper's section II-B and II-C).

use serde::{Deserialize, Serialize};

use crate::scene::Node;

/// How the two hands work together during a unit. Files spell it as [`Mode::as_str`] does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Neither hand manipulates anything.
    Idle,
    /// Exactly one hand manipulates something.
    OneArm,
    /// Both hands manipulate, independently (topologies α and β).
    Uncoordinated,
    /// Both hands manipulate the same object or unity (γ).
    Synchronous,
    /// One hand's object is brought to the object the other hand manipulates (δ and η).
    Sequential,
}

impl Mode {
    /// Every mode, in the order of the book's table.
    pub const ALL: [Mode; 5] = [
        Mode::Idle,
        Mode::OneArm,
        Mode::Uncoordinated,
        Mode::Synchronous,
        Mode::Sequential,
    ];

    /// The name used in outputs and truth files.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Idle => "idle",
            Mode::OneArm => "one_arm",
            Mode::Uncoordinated => "uncoordinated",
            Mode::Synchronous => "synchronous",
            Mode::Sequential => "sequential",
        }
    }
}

/// A maximal stretch of frames with the same interactions.
#[derive(Debug, Clone, PartialEq)]
pub struct InteractionUnit {
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// The coordination mode.
    pub mode: Mode,
    /// What the right hand manipulates.
    pub right: Option<Node>,
    /// What the left hand manipulates.
    pub left: Option<Node>,
    /// Sequential units: the dominant object (the one brought to the other).
    pub dominant: Option<Node>,
    /// Sequential units: the reference object.
    pub reference: Option<Node>,
    /// A synchronous unit in which an object passes from this hand to the other.
    pub handover_from: Option<crate::scene::Side>,
    /// A sequential unit whose reference object itself moves: the dominant arm tracks it.
    pub reference_moves: bool,
}

/// The Interaction Units of a whole recording; they tile its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordination {
    /// Frames per second.
    pub rate_hz: f64,
    /// Units in time order.
    pub units: Vec<InteractionUnit>,
    /// The robot actions that reproduce the units, in time order.
    pub primitives: Vec<Primitive>,
}

impl Coordination {
    /// How many units each mode has, in the order of [`Mode::ALL`], modes without a unit left
    /// out: what the summaries of `duet compile` and the report print.
    pub fn units_per_mode(&self) -> Vec<(Mode, usize)> {
        Mode::ALL
            .into_iter()
            .filter_map(|mode| {
                let count = self.units.iter().filter(|unit| unit.mode == mode).count();
                (count > 0).then_some((mode, count))
            })
            .collect()
    }
}

/// The two robot arms and where they stand (in the recording's fixed frame) are the
/// runtime's, so the compiler allocates to the same arms the plans drive.
pub use duet_stdlib::runtime::{Arm, Robots};

/// What a primitive does (the paper's a in ψ = {c, a, θ, m}).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Action {
    /// Move the hand (to grasp: θ is the hand in the object's frame) or the held object (to
    /// its target: θ is the object in the target's frame).
    Move,
    /// Put the held object down at a pose of the fixed frame — on a surface no tracker sees,
    /// the table: θ is the object's pose in the fixed frame.
    Place,
    /// Close the gripper.
    Grasp,
    /// Open the gripper.
    Release,
    /// Keep holding a still object.
    KeepGrasp,
    /// A learned motion of the held object on another (the target): marked, not replayed.
    MotionPattern(Pattern),
}

/// A learned motion a plan marks with a `MotionPattern` slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Pattern {
    /// Tipping the held object over another to pour into it.
    Pour,
    /// Small quick circles or strokes of the held object inside another.
    Stir,
    /// Wide strokes of the held object back and forth over a surface.
    Wipe,
}

impl Pattern {
    /// The name used in outputs, plans and truth files.
    pub fn as_str(self) -> &'static str {
        match self {
            Pattern::Pour => "pour",
            Pattern::Stir => "stir",
            Pattern::Wipe => "wipe",
        }
    }
}

impl Action {
    /// The name used in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            Action::Move => "move",
            Action::Place => "place",
            Action::Grasp => "grasp",
            Action::Release => "release",
            Action::KeepGrasp => "keep_grasp",
            Action::MotionPattern(_) => "motion_pattern",
        }
    }
}

/// One robot action, ψ = {c, a, θ, m}.
#[derive(Debug, Clone, PartialEq)]
pub struct Primitive {
    /// Index of the unit whose start the action brings about.
    pub unit: usize,
    /// Frame at which the demonstration did it.
    pub frame: usize,
    /// Coordination mode of that unit (c).
    pub mode: Mode,
    /// The action (a).
    pub action: Action,
    /// The demonstrator's hand that did it (m).
    pub hand: crate::scene::Side,
    /// The arm that will do it; `None` when neither arm reaches.
    pub arm: Option<Arm>,
    /// The object acted on.
    pub object: Node,
    /// For a move of a held object: where it goes.
    pub target: Option<Node>,
    /// θ: a relative pose (see [`Action::Move`]); identity for grasp, release, keep grasp.
    pub pose: crate::recording::Pose,
    /// Where the action happens in the fixed frame, for reachability: where the hand is (at
    /// the grasp, at the rest on the target), else where the object is.
    pub world: crate::recording::Pose,
}
