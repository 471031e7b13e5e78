# Pad layout: Logitech F710 (also F310) with the mode switch on the back at D (DirectInput;
# the kernel's hid-logitech/hid-generic, reported as "Logitech Cordless RumblePad 2"), MODE
# light off, through joy_node (= the ROS joy driver's order on Linux). teleop_node's common
# settings are in config/teleop_joy.yaml.
#
#   axes (6)  0 left stick  left(+)/right(-)      buttons (12)  0 X     6 LT
#             1 left stick  up(+)/down(-)                       1 A     7 RT
#             2 right stick left(+)/right(-)                    2 B     8 Back
#             3 right stick up(+)/down(-)                       3 Y     9 Start
#             4 d-pad left(+)/right(-)                          4 LB   10 left stick click
#             5 d-pad up(+)/down(-)                             5 RB   11 right stick click
#
# Deadman LB and turbo RB, as in teleop_twist_joy's logitech-F710.config.yaml (enable 4,
# turbo 5). With the switch at X the pad is an Xbox 360 pad to Linux: use joy_config:=xbox (a
# message of the other size is rejected here with a warning). MODE light on swaps the left
# stick and the d-pad.

axis_linear: {x: 0, y: 1, z: 3}   # left stick = image plane, right stick up/down = forward/back
enable_button: 4          # LB: deadman, hold to move; release = stop
enable_turbo_button: 5    # RB: deadman with the turbo scales
grasp_button: 1           # A: grasp the object in view (rising edge)
cancel_button: 2          # B: cancel the running grasp
auto_wrist_button: 8      # Back: automatic wrist control on/off
wrist_ccw_button: 0       # X (with the deadman, auto wrist off): turn the wrist ccw (+angular.z)
wrist_cw_button: 3        # Y: turn the wrist cw (-angular.z)
axes_count: 6
buttons_count: 12
