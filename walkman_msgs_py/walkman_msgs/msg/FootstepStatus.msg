# Footstep progress, one message per event (after IHMC's FootstepStatusMessage).
uint8 STARTED=0
uint8 COMPLETED=1
uint8 REJECTED=2
uint8 ADJUSTED=3                 # a /footstep_corrections correction merged into the plan
std_msgs/Header header           # frame_id 'odom'
uint8 status
uint32 step_index                # index in the active plan
uint8 side                       # Footstep.LEFT / Footstep.RIGHT
geometry_msgs/Pose commanded_pose # ADJUSTED: the pose adopted (after clamping)
geometry_msgs/Pose measured_pose # valid when status == COMPLETED
string reason                    # REJECTED: why; ADJUSTED: by how much, whether clamped
