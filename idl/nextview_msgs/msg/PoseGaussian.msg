# One weighted 6D Gaussian of a pose mixture (paper Eq. 1).

# The class this pose component is conditioned on (paper Eq. 2).
uint16 class_id
# Mixture weight, in [0, 1].
float64 weight
# (x, y, z, r1, r2, r3): metres in the world frame, r = theta * e the rotation vector (object -> world).
float64[6] mean
# Row-major 6x6 covariance of mean, m^2 / rad^2.
float64[36] covariance
