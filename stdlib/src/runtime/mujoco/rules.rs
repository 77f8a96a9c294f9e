//! What a physics run leaves: every object's final pose and every contact that broke a rule of
//! a good replica, each with when it happened and which arm it concerns. These are plain data,
//! so that they are built and printed without the `mujoco` feature too.

use std::collections::BTreeMap;

use super::super::Arm;
use super::super::pose::Pose;

/// Contacts deeper into the table than this break the rules (m).
pub const TABLE_PENETRATION_M: f64 = 0.005;

/// A rule of a good replica that physics checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Rule {
    /// The two arms touched (links, hands or fingers).
    ArmsTouch,
    /// A link other than a finger touched an object.
    LinkTouchesObject,
    /// Something went deeper than [`TABLE_PENETRATION_M`] into the table.
    TablePenetration,
    /// An object that both fingers of a closed gripper held left them before the gripper
    /// opened: a drop, if the object then ends off its place (the replica check decides).
    Slip,
}

impl Rule {
    /// A short name for output.
    pub fn as_str(self) -> &'static str {
        match self {
            Rule::ArmsTouch => "arms-touch",
            Rule::LinkTouchesObject => "link-touches-object",
            Rule::TablePenetration => "table-penetration",
            Rule::Slip => "slip",
        }
    }
}

/// One rule broken over a stretch of time, by one pair of things.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Which rule.
    pub rule: Rule,
    /// The arm concerned (for arms touching, `arm_x`), if any.
    pub arm: Option<Arm>,
    /// What touched what, in words (`arm_x link 7 and "cup"`).
    pub what: String,
    /// The object concerned, if any.
    pub object: Option<String>,
    /// When it first happened and last (s, robot time).
    pub first_s: f64,
    /// See `first_s`.
    pub last_s: f64,
    /// The worst penetration (m; for a slip, 0).
    pub depth_m: f64,
}

/// The result of one physics run.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsOutcome {
    /// Every object's final pose, by name.
    pub objects: BTreeMap<String, Pose>,
    /// The rules broken, by first time, then rule, then what.
    pub violations: Vec<Violation>,
    /// How long physics ran (s): the plan's robot time and the settling after it.
    pub simulated_s: f64,
    /// The physics steps taken.
    pub steps: u64,
    /// How many objects had an estimated shape.
    pub estimated_shapes: usize,
}
