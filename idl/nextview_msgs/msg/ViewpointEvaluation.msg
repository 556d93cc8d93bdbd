# One candidate viewpoint's score (paper Table II).

uint8 STATUS_OK=0
uint8 STATUS_UNREACHABLE=1
uint8 STATUS_FAILED=2

uint32 viewpoint_id
# One of the STATUS_ constants.
uint8 status
# Why the candidate was not evaluated, when status is not STATUS_OK.
string reason
# Movement cost from the current viewpoint.
float64 cost
# Expected Eq. 13 bound after observing from here, nats.
float64 expected_entropy
# Expected entropy reduction, nats.
float64 value
# Eq. 12: -alpha * expected_entropy - cost.
float64 reward
