# A correction of one step of the active plan (forward-model replanning, thesis ch. 4). The
# footstep planner merges it into the plan it walks, whatever its source (/cmd_vel or
# /footsteps), keeps the velocity command, clamps the pose to the reachable box and reports
# the outcome on /footstep_status (ADJUSTED or REJECTED). Only steps not yet lifted off change.
std_msgs/Header header           # frame_id 'odom'; stamp: when the correction was computed
builtin_interfaces/Time plan_stamp  # header.stamp of the active plan step_index counts in
uint32 step_index                # index in that active plan (/footstep_plan/active)
uint8 side                       # Footstep.LEFT / Footstep.RIGHT: the foot of that step
geometry_msgs/Pose pose          # the corrected touch-down sole pose, odom
float64 duration_change          # added to the step's swing duration [s]; 0 = timing kept
string reason                    # why (e.g. the replanning event)
