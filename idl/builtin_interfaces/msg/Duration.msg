# A span of time (ROS 2 builtin_interfaces/Duration).

int32 sec
uint32 nanosec
