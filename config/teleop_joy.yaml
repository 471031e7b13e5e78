# teleop_node's private parameters common to every pad: joystick/keyboard -> camera motion,
# automatic-wrist toggle and grasps. The pad's LAYOUT (which axis and button does what, and the
# message size) is in config/pads/<joy_config>.yaml, loaded after this file by
# teleop_joy.launch (joy_config:=xbox|ps4|ps3|f710|keyboard).
#
# The user says WHERE the camera goes and WHEN to grasp; the wrist is automatic: auto_wrist_node
# turns wrist_3 to the object in view (FastOrient on the wrist camera), the grasp supervisor
# during a grasp. The pad's auto-wrist button toggles that; with it off, its two wrist buttons
# turn the wrist about the optical axis.
#
# Camera frame (ViSP's, sim_node's camera_twist): x right, y down, z forward (optical axis).
# Every pad file follows the joy driver's signs (axes + for left and up, forward = + on the
# keyboard pad), hence the negative x/y scales.

scale_linear: {x: -0.05, y: -0.05, z: 0.05}        # [m/s] at full deflection
scale_linear_turbo: {x: -0.1, y: -0.1, z: 0.1}     # [m/s] while the turbo deadman is held
require_enable_button: true                         # no motion without the deadman
scale_wrist: 0.5          # [rad/s] the wrist buttons (auto wrist off); arm_bridge caps at max_angular
# auto_wrist (automatic wrist control at start, published latched on auto_wrist/enable; default
# true) is set by teleop_joy.launch's auto_wrist argument.

deadzone: 0.05            # stick dead band, on top of joy_node's own
timeout: 0.12             # [s] no Joy for this long -> zero motion (joy_node and keyboard_teleop
                          # repeat at 20 Hz, 0.05 s; one late message is ridden out)
check_rate: 50.0          # [Hz] staleness checks: a silent pad stops within timeout + 1/check_rate = 0.14 s
max_speed: 0.15           # [m/s] cap on the translation speed
publish_rate: 20.0        # [Hz] how often an active command is repeated on camera_twist
frame_id: wrist_camera_optical_frame   # camera_twist's frame (sim_node's ~camera_frame; "" also accepted)

grasp_action: grasp       # fastorient/GraspAction server (grasp_supervisor), relative name
grasp_timeout: 0.0        # [s] the goal's timeout; 0 = the supervisor's own
grasp_view_timeout: 0.5   # [s] the grasp button needs FastOrient's newest result to be "found"
                          # and at most this old (orientation topic); else "refused:nothing in view"

# Gaze (only with use_gaze: true, e.g. `roslaunch fastorient teleop_joy.launch use_gaze:=true`):
# a gaze point on the wrist-camera image moves the camera to centre it; dwelling grasps.
use_gaze: false
gaze_units: normalized    # normalized ([0,1], u right, v down) or pixels (size from camera_info)
gaze_gain: 0.08           # [m/s] per image half-height of offset from the centre
gaze_max_speed: 0.05      # [m/s]
gaze_center_radius: 0.08  # [half-heights] centred: no lateral motion
gaze_approach_speed: 0.0  # [m/s] forward while centred; 0 = leave the approach to the grasp
gaze_dwell_radius: 0.1    # [half-heights]
gaze_dwell_time: 1.5      # [s] dwell that requests a grasp; 0 = never
gaze_timeout: 0.3         # [s] older gaze = no gaze
