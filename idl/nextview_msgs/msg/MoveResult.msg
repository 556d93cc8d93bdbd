# A robot's answer to a goal on /nextview/goal_pose: it arrived, or it could not.

std_msgs/Header header
# ViewpointCommand.sequence_number of the goal answered; 0: matched by goal_stamp.
uint64 goal_sequence
# header.stamp of the goal_pose answered (what a robot that reads only goal_pose copies).
builtin_interfaces/Time goal_stamp
# The camera stands at the goal (and is still).
bool success
# Why not, for a failure; free text.
string message
