# A uniform grid over object poses (x, y, theta) on the table: the discretised world state space W.
# Cell (ix, iy, itheta) has its centre at origin + (ix * x_step, iy * y_step, itheta * theta_step)
# and flat index (ix * y_count + iy) * theta_count + itheta.

# The centre of cell (0, 0, 0) (m, m, rad).
geometry_msgs/Pose2D origin
# Cell sizes (m, m, rad).
float64 x_step
float64 y_step
float64 theta_step
# Cell counts per axis.
uint32 x_count
uint32 y_count
uint32 theta_count
