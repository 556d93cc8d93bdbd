# The recognizer's output for one stereo pair.

std_msgs/Header header
# Increments with every measurement.
uint64 sequence_number
# Viewpoint the images were taken from.
uint32 viewpoint_id
# World <- left optical frame at capture time.
geometry_msgs/Pose camera_pose
Detection[] detections
