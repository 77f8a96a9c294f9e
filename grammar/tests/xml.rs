//! BehaviorTree.CPP XML import: what Duet emits reads back (a main tree named elsewhere comes
//! first, leaves without a name get their default one), and everything else is an error that
//! names the element and its line.

use duet_ir::{PlanNode, PortValue};

fn error(xml: &str) -> String {
    match duet_dsl::import_xml(xml) {
        Ok(plan) => panic!("accepted: {plan:?}"),
        Err(error) => error.to_string(),
    }
}

const GOOD: &str = r#"<?xml version="1.0"?>
<!-- edited in Groot2 -->
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Pick">
    <Sequence>
      <DetectObject object="cup &amp; saucer" pose="{cup_pose}"/>
      <RetryUntilSuccessful num_attempts="3">
        <Grasp name="take" arm="arm_x" object="cup &amp; saucer"/>
      </RetryUntilSuccessful>
      <Timeout msec="5000">
        <Fallback>
          <AtPose arm="arm_x" target="{cup_pose}"/>
          <ExecuteTrajectory arm="arm_x" target="{cup_pose}"/>
        </Fallback>
      </Timeout>
      <Parallel success_count="1" failure_count="1">
        <Release arm="arm_x" object="cup &amp; saucer"/>
        <Sequence/>
      </Parallel>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Main">
    <SubTree ID="Pick" _autoremap="true"/>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Whatever"><input_port name="x">text &amp; more</input_port></Action>
  </TreeNodesModel>
</root>
"#;

#[test]
fn a_groot_tree_of_catalog_nodes_reads_back() {
    let plan = duet_dsl::import_xml(GOOD).unwrap_or_else(|error| panic!("{error}"));
    assert_eq!(plan.trees[0].id, "Main", "the main tree first");
    assert_eq!(plan.trees[1].id, "Pick");
    let names: Vec<&str> = plan
        .leaves()
        .into_iter()
        .filter_map(|leaf| {
            if let PlanNode::Leaf { name, .. } = leaf {
                Some(name.as_str())
            } else {
                None
            }
        })
        .collect();
    assert_eq!(
        names,
        [
            "DetectObject_cup___saucer_1",
            "take",
            "AtPose_3",
            "ExecuteTrajectory_4",
            "Release_cup___saucer_5"
        ]
    );
    let PlanNode::Leaf { ports, .. } = plan.leaves()[0] else {
        panic!("a leaf");
    };
    assert_eq!(
        ports[0],
        (
            "object".to_owned(),
            PortValue::Literal("cup & saucer".into())
        )
    );
    // And prints as the language, which lowers back to the same plan.
    let text = duet_dsl::print(&plan);
    let back = duet_dsl::lower("groot.duet", &text, &mut duet_dsl::NoImports)
        .unwrap_or_else(|report| panic!("{report}\n{text}"));
    assert_eq!(back.plan(), &plan, "{text}");
}

/// Imported XML is checked by the one validator, with the same rules as a DSL program: both
/// branches of this parallel drive `arm_x`.
#[test]
fn an_imported_plan_with_an_arm_in_two_parallel_branches_is_rejected() {
    let xml = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <DetectObject object="cup" pose="{cup_pose}"/>
      <Parallel success_count="2" failure_count="1">
        <ExecuteTrajectory name="one" arm="arm_x" target="{cup_pose}"/>
        <Sequence>
          <Grasp name="two" arm="arm_x" object="cup"/>
        </Sequence>
      </Parallel>
    </Sequence>
  </BehaviorTree>
</root>"#;
    let plan = duet_dsl::import_xml(xml).unwrap_or_else(|error| panic!("{error}"));
    let error = duet_backends::validate(plan.clone()).expect_err("arm_x twice at once");
    assert_eq!(error.code, duet_ir::Code::ArmInTwoBranches);
    assert_eq!(error.node, "two");
    // The same plan as a program: the same rule, shown at its span.
    let text = duet_dsl::print(&plan);
    let report = duet_dsl::check("imported.duet", &text, &mut duet_dsl::NoImports)
        .expect_err("the checker applies the same rule");
    assert_eq!(report.codes(), [duet_ir::Code::ArmInTwoBranches]);
}

#[test]
fn what_duet_does_not_read_is_an_error_naming_the_node_and_line() {
    let tree = |body: &str| {
        format!(
            "<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"Main\">\n    {body}\n  </BehaviorTree>\n</root>\n"
        )
    };
    for (xml, expected) in [
        (
            tree("<Sequence>\n      <Teleport arm=\"arm_x\"/>\n    </Sequence>"),
            "line 4: <Teleport>: unknown node 'Teleport'",
        ),
        (
            tree("<Grasp arm=\"arm_x\" object=\"cup\" speed=\"2\"/>"),
            "line 3: <Grasp>: Grasp has no port 'speed' (its ports: arm, object, force_n)",
        ),
        (
            tree("<SubTree ID=\"Other\"/>"),
            "line 3: <SubTree>: Duet's subtrees share the blackboard: _autoremap=\"true\" is needed",
        ),
        (
            tree("<Parallel success_count=\"1\" failure_count=\"2\"><Sequence/></Parallel>"),
            "line 3: <Parallel>: failure_count must be 1",
        ),
        (
            tree("<RetryUntilSuccessful><Sequence/></RetryUntilSuccessful>"),
            "line 3: <RetryUntilSuccessful>: num_attempts is needed",
        ),
        (
            tree("<Sequence name=\"steps\"/>"),
            "line 3: <Sequence>: attribute 'name' is not supported",
        ),
        (
            tree("<Timeout msec=\"5\"><Sequence/><Sequence/></Timeout>"),
            "line 3: <Timeout>: a Timeout holds exactly one node",
        ),
        (
            "<root BTCPP_format=\"3\"/>".to_owned(),
            "line 1: <root>: BTCPP_format must be \"4\"",
        ),
        (
            tree("<Sequence>"),
            "not well-formed XML",
        ),
        (
            "<root BTCPP_format=\"4\" main_tree_to_execute=\"Nope\">\n<BehaviorTree ID=\"Main\"><Sequence/></BehaviorTree>\n</root>".to_owned(),
            "main_tree_to_execute names 'Nope', which is not defined",
        ),
        (
            tree("<Sequence/>\n    <Sequence/>"),
            "line 4: <BehaviorTree>: a BehaviorTree holds exactly one node",
        ),
        ("".to_owned(), "no <root BTCPP_format=\"4\"> element"),
    ] {
        let got = error(&xml);
        assert!(got.contains(expected), "{got}\nexpected: {expected}");
    }
}
