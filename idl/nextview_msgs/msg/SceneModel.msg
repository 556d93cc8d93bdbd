# The probabilistic scene model: every object hypothesis.

std_msgs/Header header
# Increments with every published model.
uint64 sequence_number
# Sequence number of the last fused Measurement.
uint64 measurement_sequence
ObjectHypothesis[] objects
# Sum of the objects' entropy bounds, nats.
float64 total_entropy
# Every object is satisfied: the termination criterion.
bool all_satisfied
