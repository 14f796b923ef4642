# Per-joint command for the joint-level law of the thesis (App. A), applied by the driver at its rate:
#   tau = effort + kp * (position - q) + kd * (velocity - qdot), then clipped to the joint torque limit.
# header.stamp is the stamp of the state this command answers (lockstep drivers wait for it).
std_msgs/Header header
string[] name
float64[] position   # q_ref [rad]
float64[] velocity   # qdot_ref [rad/s]
float64[] effort     # tau_ref, feed-forward torque [N m]
float64[] kp         # [N m / rad]
float64[] kd         # [N m s / rad]
