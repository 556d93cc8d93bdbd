#pragma once
/// @file
/// The topics between nextview and the robot that carries its camera, all of standard or
/// nextview_msgs types, so that any robot drives the loop with a small adapter (README,
/// "Driving a robot"):
///
/// | topic                 | type                          | from    | to                  |
/// |-----------------------|-------------------------------|---------|---------------------|
/// | `nextview/goal_pose`  | geometry_msgs/PoseStamped     | planner | robot               |
/// | `nextview/move_result`| nextview_msgs/MoveResult      | robot   | planner, camera     |
/// | `tf`, `tf_static`     | tf2_msgs/TFMessage            | robot   | camera, recognizer  |
/// | `nextview/reset`      | std_msgs/Empty                | anyone  | every component     |

#include "nextview_msgs/msg/MoveResult.h"
#include "nextview_msgs/msg/ViewpointCommand.h"

namespace nextview::component {

/// The left optical frame's desired pose in the world frame; its header stamp is that of the
/// planner's camera/goto command for the same move, which a MoveResult copies.
inline constexpr const char* kGoalPoseTopic = "nextview/goal_pose";
/// The robot's answer to a goal: arrived (and still) or failed, with why.
inline constexpr const char* kMoveResultTopic = "nextview/move_result";
/// A new episode (another table) in every component, without a restart.
inline constexpr const char* kResetTopic = "nextview/reset";

/// Whether `result` answers `command`: by its sequence number, or (a robot that reads only
/// goal_pose sends sequence 0) by the goal's stamp, which is the command's.
inline bool Answers(const nextview_msgs::msg::MoveResult& result, const nextview_msgs::msg::ViewpointCommand& command) {
  return result.goal_sequence() != 0 ? result.goal_sequence() == command.sequence_number()
                                     : result.goal_stamp() == command.header().stamp();
}

}  // namespace nextview::component
