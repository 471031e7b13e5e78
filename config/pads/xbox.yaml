# Pad layout: Microsoft Xbox 360 / Xbox One pad, wired or with the wireless receiver (the
# kernel's xpad driver), through joy_node (= the ROS joy driver's order on Linux).
# teleop_node's common settings (speeds, timeout, ...) are in config/teleop_joy.yaml.
#
#   axes (8)  0 left stick  left(+)/right(-)      buttons (11)  0 A        6 Back/View
#             1 left stick  up(+)/down(-)                       1 B        7 Start/Menu
#             2 left trigger  rest +1, pressed -1               2 X        8 Guide/Xbox
#             3 right stick left(+)/right(-)                    3 Y        9 left stick click
#             4 right stick up(+)/down(-)                       4 LB      10 right stick click
#             5 right trigger rest +1, pressed -1               5 RB
#             6 d-pad left(+)/right(-)   7 d-pad up(+)/down(-)
#
# Deadman LB, turbo RB (teleop_twist_joy's xbox.config.yaml has turbo 5 = RB too; its
# enable_button 2, "left trigger", is the X button on xpad -- the triggers are axes here).
# An Xbox pad over Bluetooth (hid-microsoft/xpadneo) numbers differently: check with
# `rostopic echo /teleop/joy`; a message of another size is rejected with a warning.

axis_linear: {x: 0, y: 1, z: 4}   # left stick = image plane, right stick up/down = forward/back
enable_button: 4          # LB: deadman, hold to move; release = stop
enable_turbo_button: 5    # RB: deadman with the turbo scales
grasp_button: 0           # A: grasp the object in view (rising edge)
cancel_button: 1          # B: cancel the running grasp
auto_wrist_button: 6      # Back/View: automatic wrist control on/off
wrist_ccw_button: 2       # X (with the deadman, auto wrist off): turn the wrist ccw (+angular.z)
wrist_cw_button: 3        # Y: turn the wrist cw (-angular.z)
axes_count: 8
buttons_count: 11
