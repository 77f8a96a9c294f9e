//! Folding (`duet_dsl::fold`): a plan read back from BehaviorTree.CPP XML holds every call
//! expanded; folded with the prelude and the program's libraries, it is the plan with its
//! calls again, so it prints as the program it came from. And a tree ID that is no
//! identifier (`Unit 1`, from Groot2) prints as one and keeps its ID through the XML.

// A test that cannot build its input should stop right there.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use duet_dsl::{Library, Loaded};
use duet_ir::{Plan, PlanNode};

/// A library beside the program, read by name.
const MOVES: &str = r#"
tree pick(arm: Arm, object: Object, pose: Key, offset: Pose) {
    timeout 5 s {
        reach(arm: $arm, object: $object, pose: $pose, offset: $offset)
    }
    retry 3 {
        Grasp(arm: $arm, object: $object)
    }
}
"#;

fn load(path: &str, _importer: &str) -> Result<Loaded, String> {
    match path {
        "moves.duet" => Ok(Loaded {
            name: path.to_owned(),
            text: MOVES.to_owned(),
        }),
        _ => Err(format!("no file {path}")),
    }
}

/// The program's plan through the XML: emitted, imported, folded with `imports`, printed.
fn through_xml(text: &str, imports: &[String]) -> (Plan, String) {
    let checked = duet_dsl::check("p.duet", text, &mut load).unwrap_or_else(|r| panic!("{r}"));
    let valid = duet_backends::validate(checked.plan().clone()).expect("valid");
    let xml = duet_backends::btcpp::emit(&valid);
    let imported = duet_dsl::import_xml(&xml).unwrap_or_else(|e| panic!("{e}"));
    let library: Library =
        duet_dsl::library("p.duet", imports, &mut load).unwrap_or_else(|r| panic!("{r}"));
    let folded = duet_dsl::fold(imported, &library);
    let printed = duet_dsl::print_program(&folded, &library, imports);
    (folded, printed)
}

fn calls(plan: &Plan) -> Vec<String> {
    fn walk(node: &PlanNode, out: &mut Vec<String>) {
        match node {
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => {
                children.iter().for_each(|child| walk(child, out));
            }
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => walk(child, out),
            PlanNode::Call { tree, .. } => out.push(tree.clone()),
            PlanNode::Leaf { .. } | PlanNode::SubTree(_) => {}
        }
    }
    let mut out = Vec::new();
    for tree in &plan.trees {
        walk(&tree.root, &mut out);
    }
    out
}

/// Every shape of the prelude, each called once, as plan lowering emits them.
const EVERY_SHAPE: &str = r#"objects cup, tray, lid

tree Main {
    run Unit0_one_arm
    run Unit1_synchronous
    run Unit2_sequential
}

tree Unit0_one_arm = one_arm arm_x {
    reach(object: cup, pose: {cup_pose}, offset: (0, 0, 80) mm)
    Grasp(object: cup)
    put(pose: (500, 0, 100) mm, offset: (0, 0, 80) mm)
}

tree Unit1_synchronous = synchronous {
    reach(arm: arm_y, object: cup, pose: {cup_pose}, offset: (0, 0, -80) mm)
    Grasp(arm: arm_y, object: cup)
    carry(
        arm_a: arm_x,
        arm_b: arm_y,
        object: cup,
        target: tray,
        pose: {tray_pose},
        relative: (0, 0, 15) mm,
    )
    carry_to(arm_a: arm_x, arm_b: arm_y, object: cup, pose: (400, 0, 20) mm)
    Release(arm: arm_y, object: cup)
}

tree Unit2_sequential = sequential {
    dominant arm_y {
        track(
            reference: cup,
            pose: {cup_pose},
            offset: (0, 0, 50) mm,
            object: lid,
            relative: (0, 0, 30) mm,
        )
    }
    reference arm_x {
        hold_until(held: cup, object: lid, reference: cup, relative: (0, 0, 30) mm)
    }
}
"#;

#[test]
fn every_prelude_shape_folds_back_into_its_call() {
    let (folded, printed) = through_xml(EVERY_SHAPE, &[]);
    assert_eq!(
        calls(&folded),
        [
            "reach",
            "put",
            "reach",
            "carry",
            "carry_to",
            "track",
            "hold_until"
        ]
    );
    // The program Duet prints of the program is what comes back.
    let checked = duet_dsl::check("p.duet", EVERY_SHAPE, &mut load).expect("checks");
    assert_eq!(folded, *checked.plan_with_calls());
    assert_eq!(printed, duet_dsl::print(checked.plan_with_calls()));
    assert_eq!(
        printed, EVERY_SHAPE,
        "the program is already as Duet prints it"
    );
}

#[test]
fn a_library_the_program_imports_folds_outermost_first() {
    let text = r#"import "moves.duet"

objects cup

tree Main = one_arm arm_x {
    pick(object: cup, pose: {cup_pose}, offset: (0, 0, 80) mm)
    reach(object: cup, pose: {cup_pose}, offset: (0, 0, 200) mm)
}
"#;
    let imports = ["moves.duet".to_owned()];
    let (folded, printed) = through_xml(text, &imports);
    // `pick` calls `reach`: the whole pick folds, not the reach inside it.
    assert_eq!(calls(&folded), ["pick", "reach"]);
    assert_eq!(printed, text);
    // Without the library the pick's reach still folds, and the rest stays expanded.
    let (folded, printed) = through_xml(text, &[]);
    assert_eq!(calls(&folded), ["reach", "reach"]);
    assert!(printed.contains("retry 3"), "{printed}");
}

#[test]
fn a_shape_that_was_edited_stays_expanded() {
    let text = r#"objects cup

tree Main = one_arm arm_x {
    DetectObject(object: cup, pose: {cup_pose})
    fallback {
        AtPose(target: {cup_pose}, offset: (0, 0, 80) mm)
        ExecuteTrajectory(target: {cup_pose}, offset: (0, 0, 90) mm)
    }
    DetectObject(object: cup, pose: {cup_pose}) as look
    fallback {
        AtPose(target: {cup_pose}, offset: (0, 0, 80) mm)
        ExecuteTrajectory(target: {cup_pose}, offset: (0, 0, 80) mm)
    }
}
"#;
    // Two offsets that differ are no reach; a leaf renamed in Groot2 keeps its name, so its
    // shape is no call either.
    let (folded, printed) = through_xml(text, &[]);
    assert!(calls(&folded).is_empty(), "{printed}");
    assert_eq!(printed, text);
}

const GROOT: &str = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SubTree ID="Unit 1" _autoremap="true"/>
      <SubTree ID="reach" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Unit 1">
    <Grasp arm="arm_x" object="cup"/>
  </BehaviorTree>
  <BehaviorTree ID="reach">
    <Release arm="arm_x" object="cup"/>
  </BehaviorTree>
</root>
"#;

#[test]
fn a_tree_id_that_is_no_identifier_prints_as_one_and_keeps_its_id() {
    let plan = duet_dsl::import_xml(GROOT).unwrap_or_else(|e| panic!("{e}"));
    let folded = duet_dsl::fold(plan.clone(), Library::prelude());
    let printed = duet_dsl::print(&folded);
    assert_eq!(
        printed,
        r#"objects cup

tree Main {
    run Unit_1
    run reach_2
}

tree Unit_1 as "Unit 1" = Grasp(arm: arm_x, object: cup)

tree reach_2 as reach = Release(arm: arm_x, object: cup)
"#
    );
    // It parses and checks, and gives the IDs back: the XML is the same trees.
    let checked = duet_dsl::check("groot.duet", &printed, &mut duet_dsl::NoImports)
        .unwrap_or_else(|r| panic!("{r}\n{printed}"));
    assert_eq!(checked.plan(), &plan);
    let xml = duet_backends::btcpp::emit(&duet_backends::validate(plan).expect("valid"));
    assert!(xml.contains(r#"<BehaviorTree ID="Unit 1">"#), "{xml}");
    assert!(
        xml.contains(r#"<SubTree ID="Unit 1" _autoremap="true"/>"#),
        "{xml}"
    );
    assert_eq!(
        duet_dsl::format("groot.duet", &printed).expect("formats"),
        printed
    );
}

/// The forms of a handover unit plan lowering emits, each read back as a `handover` block.
#[test]
fn every_form_of_a_handover_prints_as_a_handover_block() {
    let program = |unit: &str, next: &str| {
        format!(
            "objects mug\n\ntree Main {{\n    run Unit0_one_arm\n    run Unit1_synchronous\n    run Unit2_one_arm\n}}\n\n\
             tree Unit0_one_arm = one_arm arm_y {{\n    reach(object: mug, pose: {{mug_pose}}, offset: (0, 0, 80) mm)\n    Grasp(object: mug)\n}}\n\n\
             tree Unit1_synchronous = {unit}\n\ntree Unit2_one_arm {next}\n"
        )
    };
    let taker = "reach(arm: arm_x, object: mug, pose: {mug_pose}, offset: (0, 0, -80) mm)\n    \
                 Grasp(arm: arm_x, object: mug)";
    let next = "{\n    Release(arm: arm_y, object: mug)\n    put(arm: arm_x, pose: (400, 0, 50) mm, offset: (0, 0, -80) mm)\n}";
    let forms = [
        // The giver keeps its grasp first, or after the taker's nodes (the left arm gives).
        format!("synchronous {{\n    KeepGrasp(arm: arm_y, object: mug)\n    {taker}\n}}"),
        format!("synchronous {{\n    {taker}\n    KeepGrasp(arm: arm_y, object: mug)\n}}"),
        // The giver does nothing in the unit; the next one opens with its release.
        format!("synchronous {{\n    {taker}\n}}"),
    ];
    for form in &forms {
        let text = program(form, next);
        let checked = duet_dsl::check("h.duet", &text, &mut duet_dsl::NoImports)
            .unwrap_or_else(|r| panic!("{r}\n{text}"));
        let printed = duet_dsl::print(checked.plan_with_calls());
        assert!(
            printed.contains("tree Unit1_synchronous = handover mug from arm_y to arm_x {"),
            "{printed}"
        );
        let (_, back) = through_xml(&printed, &[]);
        assert_eq!(back, printed);
    }
    // A taker joining an object the other arm holds on, with no release after, is a
    // synchronous unit (both arms go on to carry it), not a handover.
    let text = program(
        &forms[2],
        "= synchronous {\n    carry_to(arm_a: arm_x, arm_b: arm_y, object: mug, pose: (400, 0, 50) mm)\n}",
    );
    let checked = duet_dsl::check("h.duet", &text, &mut duet_dsl::NoImports)
        .unwrap_or_else(|r| panic!("{r}\n{text}"));
    let printed = duet_dsl::print(checked.plan_with_calls());
    assert!(
        printed.contains("tree Unit1_synchronous = synchronous {"),
        "{printed}"
    );
}

/// A node added in Groot2 shifts the numbers of every default name after it: those names are
/// still taken for default ones, so the shapes after the edit fold as before.
#[test]
fn shapes_after_a_node_added_in_groot_still_fold() {
    let checked = duet_dsl::check("p.duet", EVERY_SHAPE, &mut load).expect("checks");
    let valid = duet_backends::validate(checked.plan().clone()).expect("valid");
    let xml = duet_backends::btcpp::emit(&valid);
    let opening = "<BehaviorTree ID=\"Unit0_one_arm\">\n    <Sequence>\n";
    assert!(xml.contains(opening), "{xml}");
    let edited = xml.replacen(
        opening,
        &format!("{opening}      <DetectObject name=\"look_first\" object=\"tray\" pose=\"{{tray_pose}}\"/>\n"),
        1,
    );
    let imported = duet_dsl::import_xml(&edited).unwrap_or_else(|e| panic!("{e}"));
    let folded = duet_dsl::fold(imported, Library::prelude());
    assert_eq!(
        calls(&folded),
        [
            "reach",
            "put",
            "reach",
            "carry",
            "carry_to",
            "track",
            "hold_until"
        ]
    );
    let printed = duet_dsl::print(&folded);
    assert_eq!(printed.matches(" as ").count(), 1, "{printed}");
    assert!(
        printed.contains("DetectObject(object: tray, pose: {tray_pose}) as look_first"),
        "{printed}"
    );
}
