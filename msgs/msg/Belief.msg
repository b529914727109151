# The belief b: a probability distribution over the cells of a pose grid, sent sparsely.

# When it was computed; frame_id is the frame of the grid (the table).
std_msgs/Header header
# The id of the last TrajectoryCommand whose observation this belief includes (0: the prior,
# no observation yet), so an executive can tell an updated belief from an older one.
uint64 command_id
# The grid the cells index.
BeliefGrid grid
# w*(b): the centre of the most likely cell.
geometry_msgs/Pose2D most_likely_pose
# b(w*): the probability of the most likely cell.
float64 most_likely_probability
# H(b), the entropy of the belief (nats).
float64 entropy
# The probability that the goal condition holds (the belief is a goal when it reaches delta).
float64 goal_probability
# b(failed): the probability of the absorbing failed state (the object was knocked).
float64 failed_probability
# Flat indices (see BeliefGrid) of the cells with non-zero probability, ascending.
uint32[] cell_indices
# b(w) of those cells, in the same order; with failed_probability they sum to 1.
float64[] probabilities
