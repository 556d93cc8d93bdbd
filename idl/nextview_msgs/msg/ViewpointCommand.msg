# Move the camera to a viewpoint.

std_msgs/Header header
# Increments with every command.
uint64 sequence_number
# Index of the target viewpoint.
uint32 viewpoint_id
# World <- left optical frame to move to.
geometry_msgs/Pose target
