# Pad layout: Sony DualShock 3 / Sixaxis (PS3), USB or Bluetooth, with the kernel's hid-sony
# driver (kernel 4.12 and later, so Debian 12), through joy_node (= the ROS joy driver's order
# on Linux). teleop_node's common settings are in config/teleop_joy.yaml.
#
#   axes (6)  0 left stick  left(+)/right(-)      buttons (17)  0 Cross     9 Start
#             1 left stick  up(+)/down(-)                       1 Circle   10 PS
#             2 L2  rest +1, pressed -1                         2 Triangle 11 L3 (left stick)
#             3 right stick left(+)/right(-)                    3 Square   12 R3 (right stick)
#             4 right stick up(+)/down(-)                       4 L1       13 d-pad up
#             5 R2  rest +1, pressed -1                         5 R1       14 d-pad down
#                                                               6 L2       15 d-pad left
#                                                               7 R2       16 d-pad right
#                                                               8 Select
#
# Deadman L2 and turbo L1, as in teleop_twist_joy's ps3.config.yaml. Its indices (enable 8,
# turbo 10) are the older sixaxis layout (ps3joy, kernels before 4.12: 19 buttons, 27 axes,
# 8 = L2, 10 = L1); on this layout they would be Select and PS, so this file uses the current
# kernel's numbers. With the old layout the messages' size differs and teleop_node rejects them
# with a warning instead of moving.

axis_linear: {x: 0, y: 1, z: 4}   # left stick = image plane, right stick up/down = forward/back
enable_button: 6          # L2: deadman, hold to move; release = stop
enable_turbo_button: 4    # L1: deadman with the turbo scales
grasp_button: 0           # Cross: grasp the object in view (rising edge)
cancel_button: 1          # Circle: cancel the running grasp
auto_wrist_button: 8      # Select: automatic wrist control on/off
wrist_ccw_button: 15      # d-pad left (with the deadman, auto wrist off): turn the wrist ccw (+angular.z)
wrist_cw_button: 16       # d-pad right: turn the wrist cw (-angular.z)
axes_count: 6
buttons_count: 17
