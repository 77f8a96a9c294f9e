<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <DetectObject name="find_cup" object="cup" pose="{cup_pose}"/>
      <OpenDoor name="door" arm="arm_x"/>
    </Sequence>
  </BehaviorTree>
</root>
