# ROS 2 package of nextview_msgs, for a ROS 2 workspace (colcon build); nextview's own build
# does not use this file (it compiles the .idl files with fastddsgen, see ../CMakeLists.txt).
cmake_minimum_required(VERSION 3.8)
project(nextview_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/ClassProbability.msg msg/PoseGaussian.msg msg/ObjectHypothesis.msg msg/SceneModel.msg
  msg/Detection.msg msg/Measurement.msg msg/ViewpointCommand.msg msg/ViewpointEvaluation.msg
  msg/PlanResult.msg msg/GroundTruthObject.msg msg/GroundTruth.msg msg/StatusCounter.msg
  msg/ComponentStatus.msg msg/MoveResult.msg
  DEPENDENCIES std_msgs geometry_msgs)
ament_package()
