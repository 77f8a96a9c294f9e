//! Lowering the Interaction Units and their primitives into a plan (the paper's section
//! II-D): one subtree per unit that has actions, run in order under the main tree.
//!
//! - **one arm**: a sequence of the arm's actions;
//! - **uncoordinated**: a parallel node over one sequence per arm;
//! - **synchronous**: one sequence: both arms reach and grasp, the object moves on one path
//!   (`carry`), releases follow;
//! - **sequential**: a parallel node over the dominant arm's sequence and the reference arm
//!   holding on (`hold_until`) until the dominant object is at the reference; when the
//!   reference itself moves, the dominant arm follows it (`track`); when the reference arm
//!   grasps in the unit, both arms' reaches and grasps (and the reference brought where it is
//!   held) come first, as an uncoordinated unit of their own (`Unit<i>_grasps_uncoordinated`);
//! - a move to an object is `reach`; a move of a held object to its target reaches the target
//!   with the offset θ_OO × θ_HO;
//! - learned motions are `MotionPattern` leaves.
//!
//! The moves are calls of the standard subtrees of the DSL prelude (`stdlib/prelude.duet`),
//! whose shapes are written there once; `duet_dsl::expand` replaces each call by its body and
//! names the leaves. Leaves name catalog nodes by ID; the backends check them against the
//! catalog.

use duet_ir::{
    Action, Arm, Coordination, Mode, Node, Plan, PlanNode, PlanTree, PortValue, Pose, Primitive,
    SampledRecording, SceneGraphs, Side, pose_text,
};
use duet_stdlib::catalog::{NodeId, port};

use crate::coordination::members;

struct Lowering<'a> {
    scene: &'a SceneGraphs,
    sampled: &'a SampledRecording,
    /// Blackboard key of each object's pose, by object name.
    keys: Vec<(String, String)>,
    /// The HO θ of each arm's current grasp.
    grasp: [Option<Pose>; 2],
    /// While lowering the dominant arm of a sequential unit whose reference moves: the
    /// reference, which that arm tracks instead of going to it once.
    tracking: Option<Node>,
}

impl Lowering<'_> {
    fn name(&self, node: Node) -> String {
        self.scene.node_name(node, self.sampled)
    }

    /// The blackboard key of an object's pose: its name with everything but letters, digits and
    /// `_` replaced, made unique.
    fn key(&mut self, object: &str) -> String {
        if let Some((_, key)) = self.keys.iter().find(|(name, _)| name == object) {
            return key.clone();
        }
        let base: String = object
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let mut key = format!("{base}_pose");
        let mut n = 2;
        while self.keys.iter().any(|(_, existing)| *existing == key) {
            key = format!("{base}_pose_{n}");
            n += 1;
        }
        self.keys.push((object.to_owned(), key.clone()));
        key
    }

    /// A catalog leaf, unnamed: the DSL's expansion gives every leaf its default name.
    fn leaf(&self, id: NodeId, ports: Vec<(&str, PortValue)>) -> PlanNode {
        PlanNode::Leaf {
            id: id.as_str().to_owned(),
            name: String::new(),
            ports: ports
                .into_iter()
                .map(|(name, value)| (name.to_owned(), value))
                .collect(),
        }
    }

    /// A call of a standard subtree of the prelude (`stdlib/prelude.duet`).
    fn call(&self, tree: &str, args: Vec<(&str, PortValue)>) -> PlanNode {
        PlanNode::Call {
            tree: tree.to_owned(),
            args: args
                .into_iter()
                .map(|(name, value)| (name.to_owned(), value))
                .collect(),
        }
    }

    /// `reach`: detects `target` and brings `arm`'s gripper to target × offset, unless it is
    /// there.
    fn move_to(&mut self, arm: Arm, target: &str, offset: &Pose) -> PlanNode {
        let key = self.key(target);
        self.call(
            "reach",
            vec![
                ("arm", literal(arm.as_str())),
                ("object", literal(target)),
                ("pose", PortValue::Key(key)),
                ("offset", literal(&pose_text(offset))),
            ],
        )
    }

    /// `track`, sequential variant (b): the reference moves, so `arm` follows it — detect
    /// it, go to its pose × offset — until the held `object` is at it (`relative` in its
    /// frame).
    fn track(
        &mut self,
        arm: Arm,
        reference: &str,
        offset: &Pose,
        object: &str,
        relative: &Pose,
    ) -> PlanNode {
        let key = self.key(reference);
        self.call(
            "track",
            vec![
                ("arm", literal(arm.as_str())),
                ("reference", literal(reference)),
                ("pose", PortValue::Key(key)),
                ("offset", literal(&pose_text(offset))),
                ("object", literal(object)),
                ("relative", literal(&pose_text(relative))),
            ],
        )
    }

    fn arm_leaf(&mut self, id: NodeId, arm: Arm, object: &str) -> PlanNode {
        self.leaf(
            id,
            vec![
                (port::ARM, PortValue::Literal(arm.as_str().to_owned())),
                (port::OBJECT, PortValue::Literal(object.to_owned())),
            ],
        )
    }

    /// The nodes of one primitive of one arm.
    fn primitive(&mut self, primitive: &Primitive, arm: Arm) -> Vec<PlanNode> {
        let object = self.name(primitive.object);
        let side = primitive.hand as usize;
        match (primitive.action, primitive.target) {
            (Action::Move, None) => {
                // θ is the hand in the object's frame: the gripper's pose to reach.
                self.grasp[side] = Some(primitive.pose);
                vec![self.move_to(arm, &object, &primitive.pose)]
            }
            (Action::Move, Some(target)) => {
                let tracked = self.tracking.is_some_and(|reference| {
                    let reference = members(reference, self.scene);
                    members(target, self.scene)
                        .iter()
                        .any(|member| reference.contains(member))
                });
                let target = self.name(target);
                let offset = primitive.pose * self.grasp[side].unwrap_or_else(Pose::identity);
                if tracked {
                    vec![self.track(arm, &target, &offset, &object, &primitive.pose)]
                } else {
                    vec![self.move_to(arm, &target, &offset)]
                }
            }
            (Action::Place, _) => {
                let offset = self.grasp[side].unwrap_or_else(Pose::identity);
                vec![self.call(
                    "put",
                    vec![
                        ("arm", literal(arm.as_str())),
                        ("pose", literal(&pose_text(&primitive.pose))),
                        ("offset", literal(&pose_text(&offset))),
                    ],
                )]
            }
            (Action::Grasp, _) => vec![self.arm_leaf(NodeId::Grasp, arm, &object)],
            (Action::Release, _) => vec![self.arm_leaf(NodeId::Release, arm, &object)],
            (Action::KeepGrasp, _) => vec![self.arm_leaf(NodeId::KeepGrasp, arm, &object)],
            (Action::MotionPattern(pattern), target) => {
                let reference = target.map_or_else(|| object.clone(), |node| self.name(node));
                vec![self.leaf(
                    NodeId::MotionPattern,
                    vec![
                        (port::ARM, PortValue::Literal(arm.as_str().to_owned())),
                        (port::OBJECT, PortValue::Literal(object.clone())),
                        (
                            port::PATTERN,
                            PortValue::Literal(pattern.as_str().to_owned()),
                        ),
                        (port::REFERENCE, PortValue::Literal(reference)),
                    ],
                )]
            }
        }
    }

    fn sequence_of(&mut self, primitives: &[&Primitive], side: Side) -> Vec<PlanNode> {
        let mut nodes = Vec::new();
        for primitive in primitives.iter().filter(|primitive| primitive.hand == side) {
            let arm = primitive
                .arm
                .unwrap_or(if side == Side::Right { Arm::X } else { Arm::Y });
            nodes.extend(self.primitive(primitive, arm));
        }
        nodes
    }

    fn unit(
        &mut self,
        coordination: &Coordination,
        index: usize,
        primitives: &[&Primitive],
    ) -> PlanNode {
        let unit = &coordination.units[index];
        let arm_of = |side: Side| {
            primitives
                .iter()
                .find(|p| p.hand == side)
                .and_then(|p| p.arm)
                .unwrap_or(if side == Side::Right { Arm::X } else { Arm::Y })
        };
        self.tracking = unit
            .reference
            .filter(|_| unit.mode == Mode::Sequential && unit.reference_moves);
        let right = self.sequence_of(primitives, Side::Right);
        let left = self.sequence_of(primitives, Side::Left);
        self.tracking = None;
        match unit.mode {
            Mode::Synchronous => {
                // A shared move of one object by both hands is one coordinated trajectory.
                let shared: Vec<&&Primitive> = primitives
                    .iter()
                    .filter(|p| p.action == Action::Move && p.target.is_some())
                    .collect();
                let mut nodes = Vec::new();
                let (mut reaches, mut releases): (Vec<&Primitive>, Vec<&Primitive>) =
                    (Vec::new(), Vec::new());
                let mut places: Vec<&Primitive> = Vec::new();
                for primitive in primitives.iter().copied() {
                    match (primitive.action, primitive.target) {
                        (Action::Move, Some(_)) => {}
                        (Action::Release, _) => releases.push(primitive),
                        // A put of the object both hold is both arms' carry to that pose.
                        (Action::Place, _) => places.push(primitive),
                        _ => reaches.push(primitive),
                    }
                }
                for primitive in reaches {
                    let arm = primitive.arm.unwrap_or(arm_of(primitive.hand));
                    nodes.extend(self.primitive(primitive, arm));
                }
                // Both hands' moves of the shared object are one carry per target, in order.
                let mut carried: Vec<(String, String)> = Vec::new();
                for first in &shared {
                    let pair = (
                        self.name(first.object),
                        self.name(first.target.unwrap_or(first.object)),
                    );
                    if carried.last() == Some(&pair) {
                        continue;
                    }
                    carried.push(pair);
                    let object = self.name(first.object);
                    let target = self.name(first.target.unwrap_or(first.object));
                    let key = self.key(&target);
                    let carry = self.call(
                        "carry",
                        vec![
                            ("arm_a", literal(arm_of(Side::Right).as_str())),
                            ("arm_b", literal(arm_of(Side::Left).as_str())),
                            ("object", literal(&object)),
                            ("target", literal(&target)),
                            ("pose", PortValue::Key(key)),
                            ("relative", literal(&pose_text(&first.pose))),
                        ],
                    );
                    nodes.push(carry);
                }
                for place in places {
                    let object = self.name(place.object);
                    nodes.push(self.call(
                        "carry_to",
                        vec![
                            ("arm_a", literal(arm_of(Side::Right).as_str())),
                            ("arm_b", literal(arm_of(Side::Left).as_str())),
                            ("object", literal(&object)),
                            ("pose", literal(&pose_text(&place.pose))),
                        ],
                    ));
                }
                for primitive in releases {
                    let arm = primitive.arm.unwrap_or(arm_of(primitive.hand));
                    nodes.extend(self.primitive(primitive, arm));
                }
                PlanNode::Sequence(nodes)
            }
            Mode::Sequential => {
                let (Some(dominant), Some(reference)) = (unit.dominant, unit.reference) else {
                    return PlanNode::Sequence([right, left].concat());
                };
                let dominant_side = if unit.right == Some(dominant) {
                    Side::Right
                } else {
                    Side::Left
                };
                let reference_side = dominant_side.other();
                let (dominant_nodes, mut reference_nodes) = if dominant_side == Side::Right {
                    (right, left)
                } else {
                    (left, right)
                };
                let reference_name = self.name(reference);
                let dominant_name = self.name(dominant);
                // The reference holds on until the dominant's last move of the unit is done.
                let relative = primitives
                    .iter()
                    .rev()
                    .find(|p| {
                        p.hand == dominant_side && p.action == Action::Move && p.target.is_some()
                    })
                    .map_or_else(Pose::identity, |p| p.pose);
                let hold = self.call(
                    "hold_until",
                    vec![
                        ("arm", literal(arm_of(reference_side).as_str())),
                        ("held", literal(&reference_name)),
                        ("object", literal(&dominant_name)),
                        ("reference", literal(&reference_name)),
                        ("relative", literal(&pose_text(&relative))),
                    ],
                );
                reference_nodes.push(hold);
                parallel(vec![
                    PlanNode::Sequence(dominant_nodes),
                    PlanNode::Sequence(reference_nodes),
                ])
            }
            Mode::Uncoordinated if !right.is_empty() && !left.is_empty() => {
                parallel(vec![PlanNode::Sequence(right), PlanNode::Sequence(left)])
            }
            Mode::Idle | Mode::OneArm | Mode::Uncoordinated => {
                PlanNode::Sequence([right, left].concat())
            }
        }
    }
}

fn literal(text: &str) -> PortValue {
    PortValue::Literal(text.to_owned())
}

/// A parallel node over the non-empty `children` (BehaviorTree.CPP refuses empty control
/// nodes); one child alone needs no parallel node.
fn parallel(children: Vec<PlanNode>) -> PlanNode {
    let mut children: Vec<PlanNode> = children
        .into_iter()
        .filter(|child| !matches!(child, PlanNode::Sequence(nodes) if nodes.is_empty()))
        .collect();
    match children.len() {
        1 => children.remove(0),
        _ => PlanNode::Parallel {
            success: children.len(),
            children,
        },
    }
}

/// Splits a sequential unit's actions into its preparation and the rest: when the reference
/// arm grasps its object in the unit, each arm's leading reach and grasp (and the reference's
/// placing of what it holds where it is held) are the preparation. Otherwise none.
fn preparation<'a>(
    unit: &duet_ir::InteractionUnit,
    actions: Vec<&'a Primitive>,
) -> (Vec<&'a Primitive>, Vec<&'a Primitive>) {
    let (Some(dominant), Some(_)) = (unit.dominant, unit.reference) else {
        return (Vec::new(), actions);
    };
    if unit.mode != Mode::Sequential {
        return (Vec::new(), actions);
    }
    let reference_side = if unit.right == Some(dominant) {
        Side::Left
    } else {
        Side::Right
    };
    let leading = |side: Side, allowed: &dyn Fn(&Primitive) -> bool| -> usize {
        actions
            .iter()
            .filter(|p| p.hand == side)
            .take_while(|p| allowed(p))
            .count()
    };
    let grasping = |p: &Primitive| {
        matches!(
            (p.action, p.target),
            (Action::Move, None) | (Action::Grasp, _)
        )
    };
    let reference_count = leading(reference_side, &|p| {
        grasping(p) || p.action == Action::Place || p.action == Action::KeepGrasp
    });
    let reference_grasps = actions
        .iter()
        .filter(|p| p.hand == reference_side)
        .take(reference_count)
        .any(|p| p.action == Action::Grasp);
    if !reference_grasps {
        return (Vec::new(), actions);
    }
    let dominant_count = leading(reference_side.other(), &grasping);
    let mut taken = [0usize; 2];
    let limit = |side: Side| {
        if side == reference_side {
            reference_count
        } else {
            dominant_count
        }
    };
    actions.into_iter().partition(|p| {
        let slot = &mut taken[p.hand as usize];
        let early = *slot < limit(p.hand);
        *slot += 1;
        early
    })
}

/// The plan for `coordination` (whose primitives have their arms).
pub fn lower_plan(
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Plan {
    let mut lowering = Lowering {
        scene,
        sampled,
        keys: Vec::new(),
        grasp: [None, None],
        tracking: None,
    };
    let mut trees = Vec::new();
    let mut main = Vec::new();
    for index in 0..coordination.units.len() {
        let primitives: Vec<&Primitive> = coordination
            .primitives
            .iter()
            .filter(|p| p.unit == index)
            .collect();
        if primitives.is_empty() {
            continue;
        }
        let unit = &coordination.units[index];
        let id = format!("Unit{index}_{}", unit.mode.as_str());
        // A unit begins with the releases that end the interactions before it: the giver of a
        // handover lets go before the taker carries the object away, whatever the mode.
        let (releases, actions): (Vec<&Primitive>, Vec<&Primitive>) = primitives
            .into_iter()
            .partition(|primitive| primitive.action == Action::Release);
        let mut nodes = Vec::new();
        for release in releases {
            let arm = release.arm.unwrap_or(if release.hand == Side::Right {
                Arm::X
            } else {
                Arm::Y
            });
            nodes.extend(lowering.primitive(release, arm));
        }
        // A sequential unit that opens with the reference arm taking its object: both arms'
        // grasps come first, as an uncoordinated unit of their own, so that the reference is
        // held (and brought where it is held) before the dominant arm acts on it.
        let (preparation, actions) = preparation(unit, actions);
        if !preparation.is_empty() {
            let prepare_id = format!("Unit{index}_grasps_{}", Mode::Uncoordinated.as_str());
            let right = lowering.sequence_of(&preparation, Side::Right);
            let left = lowering.sequence_of(&preparation, Side::Left);
            nodes.push(parallel(vec![
                PlanNode::Sequence(right),
                PlanNode::Sequence(left),
            ]));
            let root = match nodes.len() {
                1 if !matches!(nodes[0], PlanNode::Leaf { .. }) => nodes.remove(0),
                _ => PlanNode::Sequence(std::mem::take(&mut nodes)),
            };
            main.push(PlanNode::SubTree(prepare_id.clone()));
            trees.push(PlanTree {
                id: prepare_id,
                root,
            });
        }
        if !actions.is_empty() {
            let body = lowering.unit(coordination, index, &actions);
            if let PlanNode::Sequence(children) = body {
                nodes.extend(children);
            } else {
                nodes.push(body);
            }
        }
        if nodes.is_empty() {
            continue;
        }
        let root = match nodes.len() {
            1 if !matches!(nodes[0], PlanNode::Leaf { .. }) => nodes.remove(0),
            _ => PlanNode::Sequence(nodes),
        };
        main.push(PlanNode::SubTree(id.clone()));
        trees.push(PlanTree { id, root });
    }
    let mut all = vec![PlanTree {
        id: "Main".into(),
        root: PlanNode::Sequence(main),
    }];
    all.extend(trees);
    Plan { trees: all }
}
