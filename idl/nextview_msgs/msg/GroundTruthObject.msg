# One object as it really is (simulation only).

uint32 instance_id
uint16 class_id
string class_name
# Object -> world.
geometry_msgs/Pose pose
