# Pad layout: keyboard_teleop's virtual pad (`rosrun fastorient keyboard_teleop joy:=/teleop/joy`;
# fastorient.teleop.keyboard.PAD is the same, test_teleop_pads checks). teleop_node's common
# settings are in config/teleop_joy.yaml.
#
#   axes (3)  0 left(+)/right(-)  keys a/d, arrows    buttons (6)  0 deadman: held while a motion
#             1 up(+)/down(-)     keys w/s, arrows                   or wrist key acts
#             2 forward(+)/back(-) keys r/f                        1 grasp (key g, one message)
#   each at the keyboard's speed (+/-), a fraction of               2 cancel (key c)
#   full deflection, so scale_linear applies as to a stick          3 auto wrist on/off (key t)
#                                                                   4 wrist ccw (key z, held)
#                                                                   5 wrist cw (key x, held)

axis_linear: {x: 0, y: 1, z: 2}
enable_button: 0          # the keyboard presses it while a motion or wrist key is held
enable_turbo_button: -1   # none
grasp_button: 1           # g
cancel_button: 2          # c
auto_wrist_button: 3      # t
wrist_ccw_button: 4       # z (auto wrist off): turn the wrist ccw (+angular.z)
wrist_cw_button: 5        # x: turn the wrist cw (-angular.z)
axes_count: 3
buttons_count: 6
