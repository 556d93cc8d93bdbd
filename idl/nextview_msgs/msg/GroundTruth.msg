# The simulated scene as it really is; for tests and the evaluator only.

std_msgs/Header header
string scene_name
GroundTruthObject[] objects
