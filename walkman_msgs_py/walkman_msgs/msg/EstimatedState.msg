# The controller's estimate of the floating base and centroidal state, from IMU, encoders and foot
# F/T sensors only (no ground truth), in frame 'odom'.
std_msgs/Header header
geometry_msgs/Pose base_pose
geometry_msgs/Twist base_twist            # linear and angular, in 'odom'
geometry_msgs/Point com_position          # [m]
geometry_msgs/Vector3 com_velocity        # [m/s]
geometry_msgs/Pose left_sole_pose
geometry_msgs/Pose right_sole_pose
bool left_contact
bool right_contact
