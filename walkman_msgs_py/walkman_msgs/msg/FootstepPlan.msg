# A footstep plan. header.frame_id: 'odom' (absolute), or 'l_sole' / 'r_sole' (relative to that sole
# where the plan is received). header.stamp = 0 means "start now".
std_msgs/Header header
Footstep[] steps
