# Time since the epoch (ROS 2 builtin_interfaces/Time).

int32 sec
uint32 nanosec
