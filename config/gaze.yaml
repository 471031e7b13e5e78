# Gaze teleoperation (launch_xml/gaze.launch loads each section into its node's private
# namespace). The surface corners are the simulated table's (fastorient.sim.gaze_scene.GazeLayout,
# markers 0-3 at bottom-left, bottom-right, top-right, top-left); measure your own for a real
# table. Uncomment a line to change it; the values shown are the defaults.

gaze_node:
  # Eye tracker -> gaze_point (PointStamped, world frame) on the table surface.
  # source: pupil            # pupil (Pupil Capture's network API) | lsl (Lab Streaming Layer)
  # pupil_remote: tcp://127.0.0.1:50020  # Pupil Remote (Pupil Capture > Network API plugin)
  # surface_name: table      # the Surface Tracker's surface ('' = any)
  # The surface's corners in world_frame [x, y, z] (m), in the order of Pupil's surface
  # coordinates, that is (0,0) bottom-left, (1,0) bottom-right, (1,1) top-right, (0,1) top-left.
  surface_corners: [[0.30, -0.48, 0.74], [1.26, -0.48, 0.74], [1.26, 0.48, 0.74], [0.30, 0.48, 0.74]]
  # world_frame: world       # frame of surface_corners and of gaze_point
  # min_confidence: 0.6      # samples below this confidence are not used
  # max_age: 0.5             # [s] older samples are stale and not used
  # reconnect_after: 2.0     # [s] silent this long: ask Pupil Remote for the port again
  # request_timeout: 1.0     # [s] Pupil Remote must answer SUB_PORT within this
  # retry_period: 1.0        # [s] between connection attempts
  # lsl_type: Gaze           # LSL source: the stream's type (x, y channels in surface coordinates)
  # lsl_name: ""             # LSL source: the stream's name ('' = the first of its type)
  # blink_confidence: 0.3    # below this confidence the eye counts as closed
  # blink_min_duration: 0.05  # [s] shortest blink
  # blink_max_duration: 0.5  # [s] longest blink

gaze_teleop_node:
  # gaze_point -> fixations (I-DT) -> the wrist camera above the look -> a confirmed grasp.
  # world_frame: world       # gaze_point in another frame is rejected with a warning
  # camera_frame: wrist_camera_optical_frame
  # rate: 30.0               # [Hz] control ticks and camera_twist while moving
  # tf_timeout: 0.25         # [s] an older camera pose holds the arm still
  # grasp_action: grasp      # the grasp supervisor's action
  # grasp_timeout: 0.0       # [s] the goal's timeout; 0 = the supervisor's
  fixation_max_dispersion: 0.01  # [m] I-DT: largest distance between two samples of a fixation
  # fixation_min_duration: 0.15    # [s] I-DT: shortest fixation
  # fixation_max_gap: 0.25   # [s] samples further apart end a fixation (lost samples, blinks)
  approach_height: 0.3       # [m] the camera goes this far above the look
  # max_speed: 0.15          # [m/s] top camera speed
  # gain: 1.5                # [1/s] speed per metre to go
  # max_angular: 0.5         # [rad/s] top levelling rate
  # angular_gain: 2.0        # [1/s] levelling rate per radian of tilt
  # level: true              # turn the optical axis straight down on the way (never about it)
  # arrive_tolerance: 0.01   # [m] the camera is there this close
  # arrive_tilt: 0.05235987755982989  # [rad] (3 deg) and this level
  # same_radius: 0.08        # [m] fixations this close are one look
  # retarget_time: 0.3       # [s] a look this long becomes the target
  # max_gap: 0.6             # [s] between fixations of one look
  # confirm: dwell           # dwell | double_blink | button (topic confirm, std_msgs/Empty)
  # dwell_time: 1.5          # [s] the look held this long after arriving confirms
  # double_blink_window: 1.0  # [s] two blinks within this confirm
  # centre_radius: 0.25      # [half-heights] FastOrient's target this close to the image centre: an object
  # capture_radius: 0.9      # [half-heights] a target this close is centred on
  # max_centring: 0.1        # [m] by at most this from the look
  # object_height: 0.02      # [m] a target's centre above the table (for centring)
  # cancel_radius: 0.12      # [m] a new look this far from the grasped place before GRASP cancels
  # gaze_timeout: 0.5        # [s] no gaze this long: arm still until a new fixation
  # detection_timeout: 0.5   # [s] an older FastOrient result does not count
