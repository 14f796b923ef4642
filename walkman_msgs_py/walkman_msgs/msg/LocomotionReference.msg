# What the planners ask of the whole-body controller, in frame 'odom' (header.frame_id).
std_msgs/Header header
geometry_msgs/Point com_position          # [m]
geometry_msgs/Vector3 com_velocity        # [m/s]
geometry_msgs/Vector3 com_acceleration    # [m/s^2]
geometry_msgs/Point zmp                   # desired ZMP [m]
geometry_msgs/Quaternion base_orientation # desired pelvis orientation
geometry_msgs/Pose left_foot_pose         # l_sole
geometry_msgs/Twist left_foot_velocity
geometry_msgs/Accel left_foot_acceleration
geometry_msgs/Pose right_foot_pose        # r_sole
geometry_msgs/Twist right_foot_velocity
geometry_msgs/Accel right_foot_acceleration
bool left_contact                         # contact schedule: the foot is (to be) in contact
bool right_contact
float64 contact_change_in                 # [s] after the stamp when the flags become next_*
bool next_left_contact                    # (inf: no change planned, next_* = the flags above)
bool next_right_contact
