# Automatic wrist control while the user drives: what auto_wrist_node is doing.
#
# The wrist_3 target comes from FastOrient's gripper angle on the wrist camera (the region nearest
# the image centre), filtered axially over recent frames; the wrist turns toward it with a
# deadband, a rate limit and hysteresis between targets. Angles in radians (REP 103).
std_msgs/Header header     # stamp = when this state was decided; frame_id = the wrist camera's frame

bool enabled               # the user's toggle (auto_wrist/enable); false = the user turns the wrist
bool tracking              # a wrist_3 set-point is being sent now (false = the wrist holds still)
string reason              # why: rotate, aligned, round, not_found, bad_frame, stale, frozen:near,
                           # frozen:fills_view, paused:grasp, off, no_joints, switching
float64 target             # [rad] the filtered wrist_3 target; NaN when there is none
float64 error              # [rad] target - measured wrist_3; NaN when there is no target
float64 gripper_angle      # [rad] the filtered gripper angle in the latest frame (vision convention); NaN if none
uint32 frames              # frames in the axial filter's window
