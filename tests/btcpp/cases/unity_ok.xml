<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="cover_then_carry">
      <SubTree ID="CoverPan" _autoremap="true"/>
      <DetectObject name="detect_stove" object="stove" pose="{stove_pose}"/>
      <Parallel name="grasp_pan_both" success_count="2" failure_count="1">
        <Sequence name="grasp_pan_x">
          <ExecuteTrajectory name="reach_pan_x" arm="arm_x" target="{pan_pose}"/>
          <Grasp name="grasp_pan_x_close" arm="arm_x" object="pan"/>
        </Sequence>
        <Sequence name="grasp_pan_y">
          <ExecuteTrajectory name="reach_pan_y" arm="arm_y" target="{pan_pose}"/>
          <Grasp name="grasp_pan_y_close" arm="arm_y" object="pan"/>
        </Sequence>
      </Parallel>
      <ExecCoordinatedTrajectory name="carry_covered_pan" arm_a="arm_x" arm_b="arm_y" object="cover+pan" target="{stove_pose}" relative="0;0;0;0;0;0;1"/>
      <ObjectAt name="pan_on_stove" object="pan" reference="stove" relative="0;0;0;0;0;0;1"/>
      <ObjectAt name="cover_still_on_pan" object="cover" reference="pan" relative="0;0;0.03;0;0;0;1"/>
      <Release name="release_pan_x" arm="arm_x" object="pan"/>
      <Release name="release_pan_y" arm="arm_y" object="pan"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="CoverPan">
    <Sequence name="cover_pan">
      <DetectObject name="detect_pan" object="pan" pose="{pan_pose}"/>
      <DetectObject name="detect_cover" object="cover" pose="{cover_pose}"/>
      <ExecuteTrajectory name="reach_cover" arm="arm_x" target="{cover_pose}"/>
      <Grasp name="grasp_cover" arm="arm_x" object="cover"/>
      <ExecuteTrajectory name="carry_cover" arm="arm_x" target="{pan_pose}"/>
      <Release name="release_cover" arm="arm_x" object="cover"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="DetectObject">
      <input_port name="object" type="std::string">the object acted on</input_port>
      <output_port name="pose" type="duet::Pose">the object&apos;s pose in the world frame</output_port>
    </Action>
    <Condition ID="AtPose">
      <input_port name="arm" type="std::string">the arm that acts: arm_x or arm_y</input_port>
      <input_port name="target" type="duet::Pose">the pose of the thing to be at (world frame)</input_port>
      <input_port name="offset" type="duet::Pose" default="0;0;0;0;0;0;1">the gripper&apos;s pose in the target&apos;s frame</input_port>
      <input_port name="tolerance_m" type="double" default="0.01">how close counts as there</input_port>
    </Condition>
    <Action ID="ExecuteTrajectory">
      <input_port name="arm" type="std::string">the arm that acts: arm_x or arm_y</input_port>
      <input_port name="target" type="duet::Pose">the pose of the thing to go to (world frame)</input_port>
      <input_port name="offset" type="duet::Pose" default="0;0;0;0;0;0;1">the gripper&apos;s pose in the target&apos;s frame</input_port>
    </Action>
    <Action ID="ExecCoordinatedTrajectory">
      <input_port name="arm_a" type="std::string">one arm holding the object</input_port>
      <input_port name="arm_b" type="std::string">the other arm holding the object</input_port>
      <input_port name="object" type="std::string">the object acted on</input_port>
      <input_port name="target" type="duet::Pose">the pose of what the object goes onto (world frame)</input_port>
      <input_port name="relative" type="duet::Pose">the object&apos;s final pose in the target&apos;s frame</input_port>
    </Action>
    <Action ID="Grasp">
      <input_port name="arm" type="std::string">the arm that acts: arm_x or arm_y</input_port>
      <input_port name="object" type="std::string">the object acted on</input_port>
      <input_port name="force_n" type="double" default="20">the grasp force</input_port>
    </Action>
    <Action ID="Release">
      <input_port name="arm" type="std::string">the arm that acts: arm_x or arm_y</input_port>
      <input_port name="object" type="std::string">the object acted on</input_port>
    </Action>
    <Action ID="KeepGrasp">
      <input_port name="arm" type="std::string">the arm that acts: arm_x or arm_y</input_port>
      <input_port name="object" type="std::string">the object acted on</input_port>
    </Action>
    <Condition ID="ObjectAt">
      <input_port name="object" type="std::string">the object acted on</input_port>
      <input_port name="reference" type="std::string">the object it should be at</input_port>
      <input_port name="relative" type="duet::Pose">the object&apos;s pose in the reference&apos;s frame</input_port>
      <input_port name="tolerance_m" type="double" default="0.01">how close counts as there</input_port>
    </Condition>
    <Action ID="MotionPattern">
      <input_port name="arm" type="std::string">the arm that acts: arm_x or arm_y</input_port>
      <input_port name="object" type="std::string">the object acted on</input_port>
      <input_port name="pattern" type="std::string">the kind of motion: wipe, pour, stir, …</input_port>
      <input_port name="reference" type="std::string">what the motion acts on</input_port>
    </Action>
  </TreeNodesModel>
</root>
