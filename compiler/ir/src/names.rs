//! The names of hands, objects and unities, as every output spells them: the timeline and
//! scene files, plans and their blackboard keys, reports, the truth files and the evaluation.
//! Each is defined here once.

use crate::recording::EntityId;
use crate::sampled::SampledRecording;
use crate::scene::{Node, SceneGraphs, Side};

/// What an entity id outside the entity table is called (a validated scene has none).
const UNKNOWN: &str = "(unknown)";

/// The name of a unity of objects: its members' names joined by `+` in alphabetical order
/// (`cover+pan`), the truth files' convention.
pub fn unity_name<'a>(members: impl IntoIterator<Item = &'a str>) -> String {
    let mut names: Vec<&str> = members.into_iter().collect();
    names.sort_unstable();
    names.join("+")
}

impl SampledRecording {
    /// The name of an entity.
    pub fn entity_name(&self, id: EntityId) -> &str {
        self.entities
            .get(id.index())
            .map_or(UNKNOWN, |entity| entity.name.as_str())
    }
}

impl SceneGraphs {
    /// The entity name of `side`'s hand, when the recording has that hand.
    pub fn hand_name<'a>(&self, side: Side, sampled: &'a SampledRecording) -> Option<&'a str> {
        self.hand(side).map(|id| sampled.entity_name(id))
    }

    /// The name of a node: a hand's entity name (its side, `right` or `left`, when the
    /// recording has no such hand), an object's name, or a unity's [`unity_name`].
    pub fn node_name(&self, node: Node, sampled: &SampledRecording) -> String {
        match node {
            Node::Hand(side) => self
                .hand_name(side, sampled)
                .unwrap_or(side.as_str())
                .to_owned(),
            Node::Object(id) => sampled.entity_name(id).to_owned(),
            Node::Unity(unity) => unity_name(
                self.unities
                    .get(unity.0 as usize)
                    .map_or(&[][..], |unity| unity.members.as_slice())
                    .iter()
                    .map(|&id| sampled.entity_name(id)),
            ),
        }
    }
}
