# Heartbeat of one component, about once a second.

uint8 STATE_STARTING=0
uint8 STATE_RUNNING=1
uint8 STATE_STOPPING=2
uint8 STATE_FAILED=3

std_msgs/Header header
# Component name, e.g. camera.
string component_name
string host
uint32 pid
# One of the STATE_ constants.
uint8 state
float64 uptime_s
StatusCounter[] counters
# Rejected inputs and failures since start.
uint64 errors_total
# The most recent error message, empty if none.
string last_error
