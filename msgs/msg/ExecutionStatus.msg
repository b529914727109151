# What the executive decided and where it stands, once per decision.

# Goal-seeking: the chosen WRT is a grasp placed at the most likely pose.
uint8 MODE_GOAL=0
# Information-gathering: the chosen WRT is the one with the best information gain.
uint8 MODE_INFORMATION=1

std_msgs/Header header
# One of the MODE_* values.
uint8 mode
# The chosen world-relative trajectory.
string wrt_name
# The command id it was sent with.
uint64 command_id
# IG: the expected entropy reduction of the chosen WRT (nats).
float64 information_gain
# FP: the probability that the chosen WRT fails (knocks the object).
float64 failure_probability
# The number of WRT executions so far in this run, this one included.
uint32 attempt
# The run is over (goal reached or attempts exhausted).
bool done
# The run ended with the goal condition holding (meaningful once done).
bool success
# How the run ended once done: success (the goal condition holds in the belief), knocked (an
# unsensed contact), infeasible, gave-up (attempts exhausted or nothing to choose) or aborted (a
# timeout, a restarted belief_estimator, a bad belief); empty while running.
string ending
# A human-readable line: why this trajectory, or why the run ended (names the timeout, the
# command id, the goal probability...).
string detail
