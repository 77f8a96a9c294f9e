//! The coordination IR: the demonstration cut into Interaction Units, each with the
//! coordination mode of the two hands (the paper's section II-B and II-C).

use crate::scene::Node;

/// How the two hands work together during a unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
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
}

/// The Interaction Units of a whole recording; they tile its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordination {
    /// Frames per second.
    pub rate_hz: f64,
    /// Units in time order.
    pub units: Vec<InteractionUnit>,
}
