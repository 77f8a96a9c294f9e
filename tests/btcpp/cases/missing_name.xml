<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <DetectObject object="cup" pose="{cup_pose}"/>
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
