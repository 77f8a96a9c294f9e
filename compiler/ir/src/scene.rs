//! The scene-graph IR: which hand manipulates what, and what rests on what, over time.
//!
//! The analysis finds [`Interaction`]s — intervals of frames during which a hand manipulates
//! an object or a unity of objects (HO), or a manipulated object rests against a background
//! object (OO) — each with its evidence. The per-frame graphs G_R[k] and G_L[k] of the paper
//! follow from them; since they change only at interaction boundaries, the IR stores them
//! run-length compressed: one [`SceneRun`] per maximal run of frames with identical graphs.
//!
//! Graphs are petgraph `DiGraphMap`s keyed by [`Node`] (entity ids, hands and interned
//! unities), so differencing two graphs is a set difference of their edges.

use petgraph::graphmap::DiGraphMap;

use crate::recording::{EntityId, Pose};

/// One of the demonstrator's hands. Files spell it as [`Side::as_str`] does; a prediction
/// that `duet score` reads may also name it by the usual entity name (`right_hand`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The right hand.
    #[serde(alias = "right_hand")]
    Right,
    /// The left hand.
    #[serde(alias = "left_hand")]
    Left,
}

impl Side {
    /// Both sides, right first.
    pub const BOTH: [Side; 2] = [Side::Right, Side::Left];

    /// The name used in outputs.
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

/// Index into [`SceneGraphs::unities`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct UnityId(pub u32);

/// A node of a scene graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Node {
    /// The graph's hand.
    Hand(Side),
    /// A single object.
    Object(EntityId),
    /// Several objects moved as one (a tray with what stands on it).
    Unity(UnityId),
}

/// Objects moved together as one unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Unity {
    /// Members, sorted by entity id.
    pub members: Vec<EntityId>,
    /// Co-information among the hand and the members while carried (bits): positive when the
    /// members share the information they carry about the hand.
    pub co_information_bits: f64,
}

/// What an edge means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Relation {
    /// The hand (tail) manipulates the object (tip) and moves it.
    Moves,
    /// The hand (tail) holds the object (tip) still.
    Holds,
    /// The manipulated object (tail) rests on or against the background object (tip).
    RestsOn,
}

impl Relation {
    /// The name used in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            Relation::Moves => "moves",
            Relation::Holds => "holds",
            Relation::RestsOn => "rests_on",
        }
    }

    /// True for hand–object relations.
    pub fn is_hand_object(self) -> bool {
        matches!(self, Relation::Moves | Relation::Holds)
    }
}

/// An edge of a scene graph and its evidence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// What the edge means.
    pub relation: Relation,
    /// Pose of the tail expressed in the tip's frame (for HO: the hand in the object's frame,
    /// the paper's T^{o}_{h}; for OO: the object in the background object's frame).
    pub relative_pose: Pose,
    /// Mutual information between hand and object motion (bits); HO edges only.
    pub mi_bits: Option<f64>,
}

/// A scene graph of one hand at one frame.
pub type HandGraph = DiGraphMap<Node, Edge>;

/// The kind of an interaction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum InteractionKind {
    /// Hand–object: `hand` manipulates `object` (an object or a unity).
    HandObject {
        /// The hand.
        hand: Side,
        /// What it manipulates.
        object: Node,
    },
    /// Object–object: `object` (manipulated by `hand`) rests against `background`.
    ObjectObject {
        /// The hand that manipulates `object`.
        hand: Side,
        /// The manipulated object or unity.
        object: Node,
        /// The background object it rests on.
        background: EntityId,
    },
}

/// A stretch of frames during which one interaction holds, with its evidence.
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// What interacts with what.
    pub kind: InteractionKind,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// Tail pose in the tip's frame, the median over the interaction.
    pub relative_pose: Pose,
    /// Peak mutual information of the hand–object motion (bits); HO only.
    pub mi_bits: Option<f64>,
    /// Sub-intervals (start, end) during which a hand holds its object still; HO only.
    pub holds: Vec<(usize, usize)>,
}

/// One run of frames over which both hands' graphs stay the same.
#[derive(Debug, Clone)]
pub struct SceneRun {
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// G_R over the run.
    pub right: HandGraph,
    /// G_L over the run.
    pub left: HandGraph,
}

impl SceneRun {
    /// The graph of one hand.
    pub fn graph(&self, side: Side) -> &HandGraph {
        match side {
            Side::Right => &self.right,
            Side::Left => &self.left,
        }
    }
}

/// Time series that explain the analysis, for reports: one per evaluated hand–object pair.
#[derive(Debug, Clone, PartialEq)]
pub struct PairSeries {
    /// The hand.
    pub hand: Side,
    /// The object.
    pub object: EntityId,
    /// Mutual information per frame (bits); NaN where not evaluated.
    pub mi_bits: Vec<f32>,
    /// Hand–object distance per frame (m); NaN where either is unobserved.
    pub distance_m: Vec<f32>,
}

/// A stretch in which an object is off every surface it rests on: in the air. At every frame
/// an object is supported, held or falling; the stretches of an airborne interval in which no
/// hand holds the object and it is not falling are `unheld`, and the analysis should leave
/// none.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Airborne {
    /// The object.
    pub object: EntityId,
    /// First frame in the air.
    pub start: usize,
    /// One past the last.
    pub end: usize,
    /// The stretches (start, end) of it in which no hand holds the object (directly or as a
    /// member of a unity) and it is not falling.
    pub unheld: Vec<(usize, usize)>,
}

/// The scene graphs of a whole recording.
#[derive(Debug, Clone)]
pub struct SceneGraphs {
    /// Frames per second of the clock the frames refer to.
    pub rate_hz: f64,
    /// Number of frames.
    pub frames: usize,
    /// The entity of each hand, if the recording has it.
    pub hands: [Option<EntityId>; 2],
    /// Interned unities, indexed by [`UnityId`].
    pub unities: Vec<Unity>,
    /// Every interaction found, ordered by start frame, then kind.
    pub interactions: Vec<Interaction>,
    /// The per-frame graphs, run-length compressed; the runs tile `0..frames`.
    pub runs: Vec<SceneRun>,
    /// Evidence time series for reports.
    pub series: Vec<PairSeries>,
    /// Every object's stretches in the air, in order of object then time, with the parts no
    /// hand holds: the label-free check of the analysis.
    pub airborne: Vec<Airborne>,
}

impl SceneGraphs {
    /// The hand entity of `side`.
    pub fn hand(&self, side: Side) -> Option<EntityId> {
        self.hands[side as usize]
    }

    /// The run holding frame `k`.
    pub fn run_at(&self, k: usize) -> Option<&SceneRun> {
        let index = self.runs.partition_point(|run| run.end <= k);
        self.runs.get(index).filter(|run| run.start <= k)
    }

    /// Builds the runs from `interactions`: a new run starts wherever an interaction starts
    /// or ends. Each graph holds the hand, the HO edges of the interactions active in the run,
    /// and the OO edges of the objects that hand manipulates.
    pub fn build_runs(frames: usize, interactions: &[Interaction]) -> Vec<SceneRun> {
        let mut cuts: Vec<usize> = interactions
            .iter()
            .flat_map(|interaction| [interaction.start, interaction.end])
            .chain([0, frames])
            .filter(|&cut| cut <= frames)
            .collect();
        cuts.sort_unstable();
        cuts.dedup();
        let mut runs = Vec::with_capacity(cuts.len());
        for pair in cuts.windows(2) {
            let (start, end) = (pair[0], pair[1]);
            if start == end {
                continue;
            }
            let mut graphs = [HandGraph::new(), HandGraph::new()];
            for side in Side::BOTH {
                graphs[side as usize].add_node(Node::Hand(side));
            }
            // HO edges first, so an OO edge always hangs off a node the hand manipulates.
            let active = interactions
                .iter()
                .filter(|interaction| interaction.start <= start && interaction.end >= end);
            let (hand_object, object_object): (Vec<&Interaction>, Vec<&Interaction>) = active
                .partition(|interaction| {
                    matches!(interaction.kind, InteractionKind::HandObject { .. })
                });
            for interaction in hand_object.into_iter().chain(object_object) {
                match interaction.kind {
                    InteractionKind::HandObject { hand, object } => {
                        let relation = if interaction
                            .holds
                            .iter()
                            .any(|&(from, to)| from <= start && to >= end)
                        {
                            Relation::Holds
                        } else {
                            Relation::Moves
                        };
                        graphs[hand as usize].add_edge(
                            Node::Hand(hand),
                            object,
                            Edge {
                                relation,
                                relative_pose: interaction.relative_pose,
                                mi_bits: interaction.mi_bits,
                            },
                        );
                    }
                    InteractionKind::ObjectObject {
                        hand,
                        object,
                        background,
                    } => {
                        let graph = &mut graphs[hand as usize];
                        if graph.contains_node(object) {
                            graph.add_edge(
                                object,
                                Node::Object(background),
                                Edge {
                                    relation: Relation::RestsOn,
                                    relative_pose: interaction.relative_pose,
                                    mi_bits: None,
                                },
                            );
                        }
                    }
                }
            }
            let [right, left] = graphs;
            runs.push(SceneRun {
                start,
                end,
                right,
                left,
            });
        }
        merge_identical_runs(runs)
    }
}

/// Two graphs are the same scene when they have the same edges with the same relations
/// (evidence may differ: it is per interaction, not per frame).
pub fn same_topology(a: &HandGraph, b: &HandGraph) -> bool {
    a.edge_count() == b.edge_count()
        && a.all_edges().all(|(from, to, edge)| {
            b.edge_weight(from, to)
                .is_some_and(|other| other.relation == edge.relation)
        })
}

fn merge_identical_runs(runs: Vec<SceneRun>) -> Vec<SceneRun> {
    let mut merged: Vec<SceneRun> = Vec::with_capacity(runs.len());
    for run in runs {
        match merged.last_mut() {
            Some(last)
                if same_topology(&last.right, &run.right)
                    && same_topology(&last.left, &run.left) =>
            {
                last.end = run.end;
            }
            _ => merged.push(run),
        }
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ho(
        hand: Side,
        object: u32,
        start: usize,
        end: usize,
        holds: Vec<(usize, usize)>,
    ) -> Interaction {
        Interaction {
            kind: InteractionKind::HandObject {
                hand,
                object: Node::Object(EntityId(object)),
            },
            start,
            end,
            relative_pose: Pose::identity(),
            mi_bits: Some(3.0),
            holds,
        }
    }

    #[test]
    fn runs_tile_the_frames_and_follow_the_interactions() {
        let pan_on_cooker = Interaction {
            kind: InteractionKind::ObjectObject {
                hand: Side::Left,
                object: Node::Object(EntityId(2)),
                background: EntityId(3),
            },
            start: 40,
            end: 90,
            relative_pose: Pose::identity(),
            mi_bits: None,
            holds: Vec::new(),
        };
        let interactions = vec![
            ho(Side::Left, 2, 10, 90, vec![(40, 90)]),
            pan_on_cooker,
            ho(Side::Right, 4, 50, 70, vec![]),
        ];
        let runs = SceneGraphs::build_runs(100, &interactions);
        let bounds: Vec<(usize, usize)> = runs.iter().map(|run| (run.start, run.end)).collect();
        assert_eq!(
            bounds,
            vec![(0, 10), (10, 40), (40, 50), (50, 70), (70, 90), (90, 100)]
        );
        let pan = Node::Object(EntityId(2));
        assert_eq!(
            runs[1]
                .left
                .edge_weight(Node::Hand(Side::Left), pan)
                .map(|edge| edge.relation),
            Some(Relation::Moves)
        );
        assert_eq!(
            runs[2]
                .left
                .edge_weight(Node::Hand(Side::Left), pan)
                .map(|edge| edge.relation),
            Some(Relation::Holds)
        );
        assert!(runs[2].left.contains_edge(pan, Node::Object(EntityId(3))));
        assert_eq!(runs[3].right.edge_count(), 1);
        assert_eq!(runs[5].left.edge_count(), 0);
    }

    #[test]
    fn identical_neighbouring_runs_merge() {
        // Two back-to-back HOs of the same hand and object give one run.
        let interactions = vec![
            ho(Side::Right, 1, 0, 10, vec![]),
            ho(Side::Right, 1, 10, 20, vec![]),
        ];
        let runs = SceneGraphs::build_runs(20, &interactions);
        assert_eq!(runs.len(), 1);
    }
}
