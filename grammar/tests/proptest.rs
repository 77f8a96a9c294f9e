//! The print → parse round trip on generated plans: any structure of control nodes, catalog
//! leaves with their ports in any order, literals of every type (hostile object names, poses
//! canonical or not, numbers as written), keys, names default or not, prelude calls, unit
//! trees shaped like the coordination blocks, and tree IDs that are no identifier. Names and
//! types only (`lower`): random plans do not run. A plan with calls, expanded and folded
//! (`duet_dsl::fold`, as an XML import does), has its calls again.

// Generators build what they test; a failure to build is a bug of the test.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use duet_ir::{Plan, PlanNode, PlanTree, PortValue, pose_text};
use duet_stdlib::catalog::{self, Direction, PortType};
use nalgebra::{Translation3, UnitQuaternion};
use proptest::prelude::*;

const OBJECTS: &[&str] = &[
    "pan",
    "cover",
    "cover+pan",
    "cup \"1\"",
    "identity",
    "tab\there",
    "bell\u{7}",
    "é",
    "arm_x",
];

fn object() -> impl Strategy<Value = String> {
    proptest::sample::select(OBJECTS).prop_map(str::to_owned)
}

fn arm() -> impl Strategy<Value = String> {
    prop_oneof![Just("arm_x".to_owned()), Just("arm_y".to_owned())]
}

fn pose() -> impl Strategy<Value = String> {
    prop_oneof![
        (
            -1.0f64..1.0,
            -1.0f64..1.0,
            -1.0f64..1.0,
            -3.2f64..3.2,
            -1.6f64..1.6,
            -3.2f64..3.2
        )
            .prop_map(|(x, y, z, r, p, w)| pose_text(&duet_ir::Pose::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(r, p, w)
            ))),
        Just("0;0;0;0;0;0;1".to_owned()),
        Just("0;0;0;0;0;0;-1".to_owned()),
        Just("0.10;0;0;0;0;0;1".to_owned()),
        Just("0.5;0;0;0;0;0;1".to_owned()),
    ]
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0.01".to_owned()),
        Just("20".to_owned()),
        Just("-3.5".to_owned()),
        Just("1e-3".to_owned()),
        Just("0.010".to_owned()),
        Just("+2".to_owned()),
        Just(".5".to_owned()),
    ]
}

fn literal(kind: PortType) -> BoxedStrategy<String> {
    match kind {
        PortType::Arm => arm().boxed(),
        PortType::Object => object().boxed(),
        PortType::Pose => pose().boxed(),
        PortType::Metres | PortType::Newtons => number().boxed(),
        PortType::Pattern => prop_oneof![Just("wipe".to_owned()), Just("pour".to_owned())].boxed(),
    }
}

fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("pan_pose".to_owned()),
        Just("cup_pose_2".to_owned()),
        Just("odd key".to_owned())
    ]
}

/// A catalog leaf: its required ports, some optional ones, in a random order; `arm` is the
/// given one when it has an arm.
fn leaf(arm_of: Option<String>) -> BoxedStrategy<PlanNode> {
    let ids: Vec<&'static str> = catalog::NODES
        .iter()
        .filter(|node| arm_of.is_none() || node.ports.iter().any(|p| p.name == "arm"))
        .map(|node| node.id)
        .collect();
    proptest::sample::select(ids)
        .prop_flat_map(move |id| {
            let node = catalog::node(id).expect("a catalog node");
            let arm_of = arm_of.clone();
            let ports: Vec<BoxedStrategy<Option<(String, PortValue)>>> = node
                .ports
                .iter()
                .map(|port| {
                    let name = port.name.to_owned();
                    let value: BoxedStrategy<PortValue> = match (port.direction, port.name) {
                        (Direction::Output, _) => key().prop_map(PortValue::Key).boxed(),
                        (Direction::Input, "arm") if arm_of.is_some() => {
                            Just(PortValue::Literal(arm_of.clone().unwrap_or_default())).boxed()
                        }
                        (Direction::Input, _) => prop_oneof![
                            4 => literal(port.kind).prop_map(PortValue::Literal),
                            1 => key().prop_map(PortValue::Key),
                        ]
                        .boxed(),
                    };
                    let required = port.default.is_none();
                    (value, any::<bool>())
                        .prop_map(move |(value, keep)| {
                            (required || keep).then(|| (name.clone(), value))
                        })
                        .boxed()
                })
                .collect();
            (ports, any::<u64>(), any::<bool>(), any::<bool>()).prop_map(
                move |(ports, shuffle, arm_first, named)| {
                    let mut ports: Vec<(String, PortValue)> = ports.into_iter().flatten().collect();
                    if !arm_first && ports.len() > 1 {
                        let by = (shuffle as usize) % ports.len();
                        ports.rotate_left(by);
                    }
                    PlanNode::Leaf {
                        id: id.to_owned(),
                        name: if named {
                            format!("my {id}")
                        } else {
                            String::new()
                        },
                        ports,
                    }
                },
            )
        })
        .boxed()
}

/// A call of a prelude subtree, every argument given, `arm` first.
fn call(arm_of: Option<String>) -> BoxedStrategy<PlanNode> {
    let library = duet_dsl::Library::prelude();
    let names: Vec<String> = library.names().map(str::to_owned).collect();
    proptest::sample::select(names)
        .prop_flat_map(move |tree| {
            let params = duet_dsl::Library::prelude()
                .params(&tree)
                .expect("a prelude subtree")
                .to_vec();
            let arm_of = arm_of.clone();
            let args: Vec<BoxedStrategy<(String, PortValue)>> = params
                .into_iter()
                .map(|(name, ty)| {
                    let value: BoxedStrategy<PortValue> = match ty {
                        duet_dsl::ParamType::Key => key().prop_map(PortValue::Key).boxed(),
                        duet_dsl::ParamType::Port(PortType::Arm) if arm_of.is_some() => {
                            Just(PortValue::Literal(arm_of.clone().unwrap_or_default())).boxed()
                        }
                        duet_dsl::ParamType::Port(kind) => {
                            literal(kind).prop_map(PortValue::Literal).boxed()
                        }
                    };
                    value.prop_map(move |value| (name.clone(), value)).boxed()
                })
                .collect();
            let tree = tree.clone();
            args.prop_map(move |args| PlanNode::Call {
                tree: tree.clone(),
                args,
            })
        })
        .boxed()
}

fn node(arm_of: Option<String>, calls: bool, trees: Vec<String>) -> BoxedStrategy<PlanNode> {
    let mut leaves: Vec<BoxedStrategy<PlanNode>> = vec![leaf(arm_of.clone())];
    if calls {
        leaves.push(call(arm_of.clone()));
    }
    if !trees.is_empty() {
        leaves.push(
            proptest::sample::select(trees)
                .prop_map(PlanNode::SubTree)
                .boxed(),
        );
    }
    let base = proptest::strategy::Union::new(leaves);
    base.prop_recursive(3, 24, 4, |inner| {
        let children = proptest::collection::vec(inner.clone(), 1..4);
        prop_oneof![
            children.clone().prop_map(PlanNode::Sequence),
            children.clone().prop_map(PlanNode::Fallback),
            (children, any::<usize>()).prop_map(|(children, n)| PlanNode::Parallel {
                success: 1 + n % children.len(),
                children,
            }),
            (inner.clone(), proptest::option::of(1u32..5)).prop_map(|(child, attempts)| {
                PlanNode::Retry {
                    attempts,
                    child: Box::new(child),
                }
            }),
            (inner, prop_oneof![1u64..5000, Just(5000), Just(120_000)]).prop_map(
                |(child, msec)| PlanNode::Timeout {
                    msec,
                    child: Box::new(child),
                }
            ),
        ]
    })
    .boxed()
}

/// A unit tree shaped like a coordination block (or not quite).
fn unit(calls: bool) -> BoxedStrategy<(String, PlanNode)> {
    let one = |arm: &str| {
        proptest::collection::vec(node(Some(arm.to_owned()), calls, Vec::new()), 1..3)
            .prop_map(PlanNode::Sequence)
    };
    prop_oneof![
        one("arm_y").prop_map(|root| ("Unit1_one_arm".to_owned(), root)),
        (one("arm_x"), one("arm_y")).prop_map(|(a, b)| (
            "Unit2_sequential".to_owned(),
            PlanNode::Parallel {
                success: 2,
                children: vec![a, b]
            }
        )),
        (one("arm_y"), one("arm_x")).prop_map(|(a, b)| (
            "Unit3_uncoordinated".to_owned(),
            PlanNode::Parallel {
                success: 2,
                children: vec![a, b]
            }
        )),
        (object(), one("arm_y")).prop_map(|(object, rest)| {
            let PlanNode::Sequence(mut nodes) = rest else {
                unreachable!()
            };
            nodes.insert(
                0,
                PlanNode::Leaf {
                    id: "KeepGrasp".into(),
                    name: String::new(),
                    ports: vec![
                        ("arm".into(), PortValue::Literal("arm_x".into())),
                        ("object".into(), PortValue::Literal(object.clone())),
                    ],
                },
            );
            nodes.push(PlanNode::Leaf {
                id: "Grasp".into(),
                name: String::new(),
                ports: vec![
                    ("arm".into(), PortValue::Literal("arm_y".into())),
                    ("object".into(), PortValue::Literal(object)),
                ],
            });
            ("Unit4_synchronous".to_owned(), PlanNode::Sequence(nodes))
        }),
        node(None, calls, Vec::new()).prop_map(|root| ("Unit5_synchronous".to_owned(), root)),
    ]
    .boxed()
}

/// The ID of the helper tree: an identifier, or one a program cannot name a tree with (from
/// Groot2: spaces, a leading digit, a catalog node's or a prelude subtree's name), which
/// prints as `tree NAME as "ID"`.
fn helper_id() -> impl Strategy<Value = String> {
    proptest::sample::select(vec![
        "Helper", "Unit 1", "9 lives", "Grasp", "reach", "tür-2",
    ])
    .prop_map(str::to_owned)
}

fn plan(calls: bool) -> impl Strategy<Value = Plan> {
    helper_id().prop_flat_map(move |helper_id| plan_with_helper(calls, helper_id))
}

fn plan_with_helper(calls: bool, helper_id: String) -> impl Strategy<Value = Plan> {
    (
        proptest::collection::vec(unit(calls), 1..4),
        node(None, calls, vec![helper_id.clone()]),
        node(None, calls, Vec::new()),
    )
        .prop_map(move |(units, main_extra, helper)| {
            let mut trees = Vec::new();
            let mut runs = Vec::new();
            for (index, (id, root)) in units.into_iter().enumerate() {
                let id = format!("{id}_{index}").replacen(&format!("_{index}"), "", 1);
                let id = format!("U{index}{id}");
                runs.push(PlanNode::SubTree(id.clone()));
                trees.push(PlanTree { id, root });
            }
            runs.push(main_extra);
            let mut all = vec![PlanTree {
                id: "Main".into(),
                root: PlanNode::Sequence(runs),
            }];
            all.extend(trees);
            all.push(PlanTree {
                id: helper_id.clone(),
                root: helper,
            });
            Plan { trees: all }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn printed_plans_without_calls_parse_back(mut plan in plan(false)) {
        plan.name_leaves();
        let text = duet_dsl::print(&plan);
        let back = duet_dsl::lower("generated.duet", &text, &mut duet_dsl::NoImports);
        let back = back.map_err(|report| format!("{report}\n{text}"));
        prop_assert!(back.is_ok(), "{}", back.err().unwrap_or_default());
        let back = back.unwrap();
        prop_assert_eq!(back.plan(), &plan, "{}", text);
        let formatted = duet_dsl::format("generated.duet", &text).map_err(|r| r.render());
        prop_assert_eq!(formatted.as_ref(), Ok(&text));
    }

    #[test]
    fn printed_plans_with_calls_parse_back_with_their_calls(plan in plan(true)) {
        let text = duet_dsl::print(&plan);
        let back = duet_dsl::lower("generated.duet", &text, &mut duet_dsl::NoImports);
        let back = back.map_err(|report| format!("{report}\n{text}"));
        prop_assert!(back.is_ok(), "{}", back.err().unwrap_or_default());
        let back = back.unwrap();
        prop_assert_eq!(back.plan_with_calls(), &plan, "{}", text);
        // Expanding the plan, or lowering its text expanded, is the same.
        let expanded = duet_dsl::expand(plan.clone()).map_err(|e| e.to_string());
        prop_assert_eq!(expanded.as_ref(), Ok(back.plan()));
        // And folding the expanded plan gives back its calls (what an XML import prints).
        let folded = duet_dsl::fold(back.plan().clone(), duet_dsl::Library::prelude());
        prop_assert_eq!(&folded, &plan, "{}", text);
    }
}
