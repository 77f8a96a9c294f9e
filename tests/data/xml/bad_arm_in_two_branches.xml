<?xml version="1.0"?>
<!-- Edited by hand: both branches of the parallel drive arm_x at once. -->
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <DetectObject object="cup" pose="{cup_pose}"/>
      <DetectObject object="pan" pose="{pan_pose}"/>
      <Parallel success_count="2" failure_count="1">
        <ExecuteTrajectory name="to_cup" arm="arm_x" target="{cup_pose}"/>
        <ExecuteTrajectory name="to_pan" arm="arm_x" target="{pan_pose}"/>
      </Parallel>
    </Sequence>
  </BehaviorTree>
</root>
