# One recognized object in one measurement.

# Class likelihoods of this detection.
ClassProbability[] classes
# Measured pose as a mixture, one component per plausible class or symmetry.
PoseGaussian[] components
# Features matched to the database model.
uint32 matched_features
# Features the model predicts visible from this view.
uint32 expected_features
