# One world-relative trajectory tau, relativised to an estimated object pose e, for the arm to
# execute as guarded moves between its joint via-points.

# When it was issued; frame_id is the frame of estimated_pose (the table).
std_msgs/Header header
# Unique per command; the ContactObservation that answers it carries the same id.
uint64 command_id
# The name of the world-relative trajectory in the WRT library.
string wrt_name
# The object pose e the trajectory is relativised to (x, y in m, theta in rad, in header.frame_id).
geometry_msgs/Pose2D estimated_pose
# tau(e): the joint via-points, from the first waypoint to the last.
trajectory_msgs/JointTrajectory trajectory
# Stop at the first sensed contact (a guarded move); false replays the path regardless (retreat).
bool guarded
# Close the hand at the end of the trajectory (a grasp).
bool close_hand
