# The outcome of one guarded execution of a world-relative trajectory (guardedExecute in the
# paper): where the arm stopped (phi) and what the local sensors read there (c).

# A sensed contact stopped the move before the trajectory's end.
uint8 OUTCOME_CONTACT=0
# The trajectory ran to its end without a sensed contact (the hand then closed, if asked to).
uint8 OUTCOME_COMPLETED=1
# A contact that cannot be sensed (back of the hand or of a finger, the arm): the object was knocked.
uint8 OUTCOME_FAILED=2
# The trajectory was not kinematically feasible and was not run.
uint8 OUTCOME_INFEASIBLE=3

# When the move stopped; frame_id is the robot's base frame.
std_msgs/Header header
# The id of the TrajectoryCommand this answers.
uint64 command_id
# One of the OUTCOME_* values.
uint8 outcome
# Index in the command's via-points of the one the move was heading to when it stopped.
uint32 waypoint_index
# Names of the arm joints, in the order of joint_positions.
string[] joint_names
# Arm joint angles where the motion stopped (rad).
float64[] joint_positions
# Names of the local contact sensors, e.g. f1_tip, f2_tip, f3_tip, palm.
string[] sensor_names
# Per sensor, in the order of sensor_names: whether it sensed a contact.
bool[] touched
# Per sensor: the magnitude of the sensed force (N).
float64[] forces
# Hand joint angles at the end (rad): spread, then fingers 1, 2, 3 proximal, after closing or
# the preshape held; empty if the arm cannot read them (the WRT's preshape is then assumed).
float64[] finger_angles
