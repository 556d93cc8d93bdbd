# One object instance: class histogram times class-conditioned pose mixture (paper Eq. 2).

# Stable id of this object instance in the scene model.
uint32 instance_id
# Class histogram P(C), sums to 1.
ClassProbability[] classes
# Pose mixture p(phi | C), each component tagged with its class.
PoseGaussian[] components
# Eq. 13 upper bound of the differential entropy, nats.
float64 entropy_upper_bound
# entropy_upper_bound is under the configured threshold.
bool satisfied
# Measurements fused into this instance.
uint32 observations
