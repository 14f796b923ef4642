# Whole-body controller diagnostics, one per control tick (or decimated by a parameter).
uint8 OK=0
uint8 QP_FAILED=1        # solver failed: a safe fallback command was sent
uint8 NO_REFERENCE=2     # holding the initial stance
uint8 INPUT_REJECTED=3   # a malformed input was dropped
std_msgs/Header header
uint8 status
string message
float64 dynamics_time    # [s]
float64 assembly_time    # [s]
float64 solve_time       # [s]
int32 qp_iterations
string[] task_names
float64[] task_errors
geometry_msgs/Point com_position          # estimated [m], 'odom'
geometry_msgs/Point com_desired
geometry_msgs/Point cop_left              # measured CoP of each foot, 'odom'
geometry_msgs/Point cop_right
geometry_msgs/Point cop_left_desired      # CoP of each foot's QP wrench, 'odom'
geometry_msgs/Point cop_right_desired
geometry_msgs/Point zmp_measured          # total
geometry_msgs/Point zmp_desired
geometry_msgs/Wrench wrench_left          # contact wrenches from the QP, at the sole, 'odom'
geometry_msgs/Wrench wrench_right
bool left_contact
bool right_contact
