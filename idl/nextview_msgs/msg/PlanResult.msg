# The planner's decision with every candidate's score.

std_msgs/Header header
# SceneModel.sequence this plan was made from.
uint64 scene_sequence
# greedy, random, incremental, lookahead, ...
string strategy
ViewpointEvaluation[] candidates
uint32 chosen_viewpoint
# The model is satisfied or the step limit is reached: no move.
bool terminate
# Wall time spent planning, milliseconds.
float64 planning_ms
