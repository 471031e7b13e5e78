# Pad layout: Sony DualShock 4 (PS4), USB or Bluetooth, with the kernel's hid-sony driver
# (Debian 12's; hid-playstation numbers the same up to kernel 6.x), through joy_node
# (= the ROS joy driver's order on Linux). teleop_node's common settings are in
# config/teleop_joy.yaml.
#
#   axes (8)  0 left stick  left(+)/right(-)      buttons (13)  0 Cross     7 R2
#             1 left stick  up(+)/down(-)                       1 Circle    8 Share
#             2 L2  rest +1, pressed -1                         2 Triangle  9 Options
#             3 right stick left(+)/right(-)                    3 Square   10 PS
#             4 right stick up(+)/down(-)                       4 L1       11 L3 (left stick)
#             5 R2  rest +1, pressed -1                         5 R1       12 R3 (right stick)
#             6 d-pad left(+)/right(-)   7 d-pad up(+)/down(-)  6 L2
#
# Deadman L2 and turbo L1, as in teleop_twist_joy's ps4.config.yaml (enable 6, turbo 4).
# ds4drv and older kernels number differently: check with `rostopic echo /teleop/joy`; a
# message of another size is rejected with a warning.

axis_linear: {x: 0, y: 1, z: 4}   # left stick = image plane, right stick up/down = forward/back
enable_button: 6          # L2: deadman, hold to move; release = stop
enable_turbo_button: 4    # L1: deadman with the turbo scales
grasp_button: 0           # Cross: grasp the object in view (rising edge)
cancel_button: 1          # Circle: cancel the running grasp
auto_wrist_button: 8      # Share: automatic wrist control on/off
wrist_ccw_button: 3       # Square (with the deadman, auto wrist off): turn the wrist ccw (+angular.z)
wrist_cw_button: 2        # Triangle: turn the wrist cw (-angular.z)
axes_count: 8
buttons_count: 13
