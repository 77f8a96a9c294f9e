//! The prelude's standard subtrees expand into exactly the shapes plan lowering relies on
//! (port order as written, leaves unnamed until `name_leaves`), and the prelude is in the
//! canonical layout.

use duet_ir::{Plan, PlanNode, PlanTree, PortValue};

fn lit(text: &str) -> PortValue {
    PortValue::Literal(text.into())
}

fn key(text: &str) -> PortValue {
    PortValue::Key(text.into())
}

fn leaf(id: &str, ports: &[(&str, PortValue)]) -> PlanNode {
    PlanNode::Leaf {
        id: id.into(),
        name: String::new(),
        ports: ports
            .iter()
            .map(|(name, value)| ((*name).to_owned(), value.clone()))
            .collect(),
    }
}

fn call(tree: &str, args: &[(&str, PortValue)]) -> PlanNode {
    PlanNode::Call {
        tree: tree.into(),
        args: args
            .iter()
            .map(|(name, value)| ((*name).to_owned(), value.clone()))
            .collect(),
    }
}

/// Expands `call` alone and returns its node, its leaves named as a whole plan names them.
fn expanded(call: PlanNode) -> PlanNode {
    let plan = Plan {
        trees: vec![PlanTree {
            id: "Main".into(),
            root: call,
        }],
    };
    let mut plan = duet_dsl::expand(plan).unwrap_or_else(|error| panic!("{error}"));
    plan.trees.remove(0).root
}

/// The same node with every leaf named as `name_leaves` would.
fn named(node: PlanNode) -> PlanNode {
    let mut plan = Plan {
        trees: vec![PlanTree {
            id: "Main".into(),
            root: node,
        }],
    };
    plan.name_leaves();
    plan.trees.remove(0).root
}

const OFFSET: &str = "0.01;0;0.08;0;0;0;1";
const RELATIVE: &str = "0;0;0.04;0;0;0.707107;0.707107";

#[test]
fn reach_detects_then_goes_unless_there() {
    let got = expanded(call(
        "reach",
        &[
            ("arm", lit("arm_x")),
            ("object", lit("cup")),
            ("pose", key("cup_pose")),
            ("offset", lit(OFFSET)),
        ],
    ));
    let want = PlanNode::Sequence(vec![
        leaf(
            "DetectObject",
            &[("object", lit("cup")), ("pose", key("cup_pose"))],
        ),
        PlanNode::Fallback(vec![
            leaf(
                "AtPose",
                &[
                    ("arm", lit("arm_x")),
                    ("target", key("cup_pose")),
                    ("offset", lit(OFFSET)),
                ],
            ),
            leaf(
                "ExecuteTrajectory",
                &[
                    ("arm", lit("arm_x")),
                    ("target", key("cup_pose")),
                    ("offset", lit(OFFSET)),
                ],
            ),
        ]),
    ]);
    assert_eq!(got, named(want));
}

#[test]
fn carry_detects_the_target_then_moves_both_arms_on_one_path() {
    let got = expanded(call(
        "carry",
        &[
            ("arm_a", lit("arm_x")),
            ("arm_b", lit("arm_y")),
            ("object", lit("tray")),
            ("target", lit("table")),
            ("pose", key("table_pose")),
            ("relative", lit(RELATIVE)),
        ],
    ));
    let want = PlanNode::Sequence(vec![
        leaf(
            "DetectObject",
            &[("object", lit("table")), ("pose", key("table_pose"))],
        ),
        leaf(
            "ExecCoordinatedTrajectory",
            &[
                ("arm_a", lit("arm_x")),
                ("arm_b", lit("arm_y")),
                ("object", lit("tray")),
                ("target", key("table_pose")),
                ("relative", lit(RELATIVE)),
            ],
        ),
    ]);
    assert_eq!(got, named(want));
}

#[test]
fn carry_to_moves_both_arms_to_a_pose_of_the_fixed_frame() {
    let got = expanded(call(
        "carry_to",
        &[
            ("arm_a", lit("arm_x")),
            ("arm_b", lit("arm_y")),
            ("object", lit("box")),
            ("pose", lit(RELATIVE)),
        ],
    ));
    let want = PlanNode::Sequence(vec![leaf(
        "ExecCoordinatedTrajectory",
        &[
            ("arm_a", lit("arm_x")),
            ("arm_b", lit("arm_y")),
            ("object", lit("box")),
            ("target", lit(RELATIVE)),
            ("relative", lit("0;0;0;0;0;0;1")),
        ],
    )]);
    assert_eq!(got, named(want));
}

#[test]
fn hold_until_keeps_the_grasp_in_a_retry_without_limit() {
    let got = expanded(call(
        "hold_until",
        &[
            ("arm", lit("arm_y")),
            ("held", lit("pan")),
            ("object", lit("cover")),
            ("reference", lit("pan")),
            ("relative", lit(RELATIVE)),
        ],
    ));
    let want = PlanNode::Retry {
        attempts: None,
        child: Box::new(PlanNode::Sequence(vec![
            leaf(
                "KeepGrasp",
                &[("arm", lit("arm_y")), ("object", lit("pan"))],
            ),
            leaf(
                "ObjectAt",
                &[
                    ("object", lit("cover")),
                    ("reference", lit("pan")),
                    ("relative", lit(RELATIVE)),
                ],
            ),
        ])),
    };
    assert_eq!(got, named(want));
}

#[test]
fn track_follows_the_moving_reference_until_the_object_is_there() {
    let got = expanded(call(
        "track",
        &[
            ("arm", lit("arm_x")),
            ("reference", lit("pan")),
            ("pose", key("pan_pose")),
            ("offset", lit(OFFSET)),
            ("object", lit("cover")),
            ("relative", lit(RELATIVE)),
        ],
    ));
    let want = PlanNode::Retry {
        attempts: None,
        child: Box::new(PlanNode::Sequence(vec![
            leaf(
                "DetectObject",
                &[("object", lit("pan")), ("pose", key("pan_pose"))],
            ),
            leaf(
                "ExecuteTrajectory",
                &[
                    ("arm", lit("arm_x")),
                    ("target", key("pan_pose")),
                    ("offset", lit(OFFSET)),
                ],
            ),
            leaf(
                "ObjectAt",
                &[
                    ("object", lit("cover")),
                    ("reference", lit("pan")),
                    ("relative", lit(RELATIVE)),
                ],
            ),
        ])),
    };
    assert_eq!(got, named(want));
}

#[test]
fn calls_expand_in_place_and_leaves_are_numbered_over_the_expanded_plan() {
    let plan = Plan {
        trees: vec![PlanTree {
            id: "Main".into(),
            root: PlanNode::Sequence(vec![
                call(
                    "reach",
                    &[
                        ("arm", lit("arm_x")),
                        ("object", lit("cup")),
                        ("pose", key("cup_pose")),
                        ("offset", lit(OFFSET)),
                    ],
                ),
                leaf("Grasp", &[("arm", lit("arm_x")), ("object", lit("cup"))]),
            ]),
        }],
    };
    let plan = duet_dsl::expand(plan).unwrap_or_else(|error| panic!("{error}"));
    let PlanNode::Sequence(nodes) = &plan.trees[0].root else {
        panic!("a sequence");
    };
    assert!(matches!(&nodes[1], PlanNode::Leaf { name, .. } if name == "Grasp_cup_4"));
}

#[test]
fn bad_calls_are_errors_naming_the_subtree() {
    for (args, problem) in [
        (vec![("arm", lit("arm_x"))], "argument 'object' is missing"),
        (
            vec![
                ("arm", lit("arm_x")),
                ("object", lit("cup")),
                ("pose", lit("not a key")),
                ("offset", lit(OFFSET)),
            ],
            "parameter 'pose' takes a key",
        ),
        (vec![("speed", lit("1"))], "it has no parameter 'speed'"),
    ] {
        let plan = Plan {
            trees: vec![PlanTree {
                id: "Main".into(),
                root: call("reach", &args),
            }],
        };
        let error = duet_dsl::expand(plan).expect_err("a bad call");
        assert_eq!(error.tree, "reach");
        assert_eq!(error.problem, problem);
    }
    let plan = Plan {
        trees: vec![PlanTree {
            id: "Main".into(),
            root: call("teleport", &[]),
        }],
    };
    assert_eq!(
        duet_dsl::expand(plan).expect_err("unknown").to_string(),
        "call of subtree 'teleport': no such subtree"
    );
}

#[test]
fn the_prelude_defines_the_standard_subtrees_and_is_formatted() {
    let names: Vec<&str> = duet_dsl::Library::prelude().names().collect();
    for standard in ["reach", "carry", "carry_to", "hold_until", "track"] {
        assert!(names.contains(&standard), "{standard} in {names:?}");
    }
    let prelude = duet_stdlib::prelude::PRELUDE;
    assert_eq!(
        duet_dsl::format("prelude.duet", prelude).unwrap_or_else(|report| panic!("{report}")),
        prelude
    );
    duet_dsl::check("prelude.duet", "", &mut duet_dsl::NoImports)
        .unwrap_or_else(|report| panic!("{report}"));
}
