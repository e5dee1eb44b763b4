<?xml version="1.0"?>
<!-- Nav2's navigate_to_pose_w_replanning_and_recovery.xml, read unchanged from the file beside this one, to a
     location of the building: GoalPose does what Nav2's bt_navigator does before it ticks the tree. -->
<root BTCPP_format="4" main_tree_to_execute="NavigateToLocation">
  <include path="navigate_to_pose_w_replanning_and_recovery.xml"/>
  <BehaviorTree ID="NavigateToLocation">
    <Sequence>
      <GoalPose location="{location}" goal="{goal}"/>
      <SubTree ID="NavigateToPoseWReplanningAndRecovery" goal="{goal}"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="NavigateToLocation">
      <input_port name="location" type="std::string" default="l1_113">where to go</input_port>
    </SubTree>
  </TreeNodesModel>
</root>
