# One step of a footstep plan (after IHMC's FootstepDataMessage).
uint8 LEFT=0
uint8 RIGHT=1
uint8 side
geometry_msgs/Pose pose          # sole pose at touch-down, in the plan's header.frame_id
float64 swing_height             # apex height of the swing foot [m]; 0 = planner default
float64 swing_duration           # single support of this step [s]; 0 = planner default
float64 transfer_duration        # double support before lift-off [s]; 0 = planner default
