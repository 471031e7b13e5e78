# The simulated set-up (bringup_sim.launch loads this file before it starts the nodes, so every
# entry lands in that node's private namespace). The launch file's args (object, background,
# approach, yaw, seed, gui, camera_rate, real_time_factor, grasp_timeout) are set after this file
# and win over it. Uncomment a line to change it; the values shown are the defaults.

sim_node:
  # The stand-in for ur_robot_driver (joint_group_vel_controller/command, joint_states) and the
  # gripper driver (gripper_controller/gripper_cmd); the scene is set by the launch file's args.
  # object: banana            # the target object
  # background: beige         # beige | white | dark | desk | open_lab
  # approach: top             # top | lateral | angulated | variable
  # yaw: ""                   # [rad] the object's yaw; "" = drawn from the seed
  # seed: 0                   # places the object and the clutter
  # gui: false                # open PyBullet's window
  renderer: auto             # auto | tiny | egl: auto loads the eglRenderer plugin when it draws
  # render_thread: true      # real time: render the wrist camera on a second PyBullet client
  #                           #   in its own process, so a slow frame holds up neither the physics
  #                           #   nor joint_states (lock-step and gui render on the sim thread);
  #                           #   false: render on the simulation thread
  # camera_rate: 15.0         # [Hz] wrist camera (simulated time)
  # state_rate: 50.0          # [Hz] joint_states, tf world -> target_object, gripper feedback
  # real_time_factor: 1.0     # simulated s per wall s; 0 = as fast as it goes
  # lockstep: false           # true: simulated time advances only through the `step` service
  # publish_clock: false      # publish /clock (always on in lock-step)
  # command_timeout: 0.5      # [s, simulated] an older velocity command stops the arm (the
  #                           #   stand-in's own safety net; ur_robot_driver holds the last one)
  # gripper_tolerance: 0.002  # [m] a gripper goal is reached this close to its gap
  # gripper_stall_speed: 0.01  # [m/s] the gap changing slower than this is not moving
  # gripper_stall_steps: 12   # physics steps not moving before the goal ends stalled
  # gripper_timeout: 3.0      # [s, simulated] a gripper goal that neither reaches nor stalls ends
  # evaluation_services: true  # false: no reset_scene, get_ground_truth, motion, stop,
  #                           #   hide_object, step (tf world -> target_object stays)
  # camera_frame: wrist_camera_optical_frame  # the image's frame_id
  # base_frame: base_link
  # world_frame: world
  # object_frame: target_object  # the target's true pose (scoring only)
  # service_timeout: 60.0     # [s, wall] a service waits this long for the simulation thread
  # More objects and the simulated gaze user (fastorient.ros.sim_gaze_user, config/gaze.yaml):
  # extra_objects: ""         # "name x y [yaw]; ..." (world m, rad), spawned after every reset;
  #                           #   true poses on tf world -> extra_object_<i> (scoring only)
  # gaze_user: false          # the simulated gaze user: surface markers, head camera at the
  #                           #   seat, and a Pupil Capture stand-in serving its gaze
  # gaze_user_port: 50020     # Pupil Remote port of the stand-in (gaze_node's ~pupil_remote)
  # gaze_user_surface: table  # the surface name it publishes (gaze_node's ~surface_name)
  # gaze_user_seed: 0         # the user's noise, blinks, calibration offset (plus the scene seed)
  # gaze_user_intent: object 0  # what the user looks at first; then topic gaze_user/intent

grasp_supervisor:
  # The grasp through the robot interface only (camera_twist and wrist_command to
  # arm_bridge_node, the gripper action, joint_states, tf); bringup_sim.launch sets surface_z
  # from its table_height arg and timeout from grasp_timeout.
  n_frames: 15               # ORIENT: frames in the estimate (the paper's 15)
  # rate: 50.0               # [Hz] supervisor ticks (the arm bridge's watchdog is 0.1 s)
  # info_timeout: 5.0        # [s] wait for camera_info, joint_states, tf and the gripper at a goal's start
  # tf_timeout: 0.25         # [s] an older camera pose from tf is no pose: nothing moves on it
  # settle_timeout: 1.0      # [s] at the end, wait this long at most for the arm to stop
  # camera_frame: wrist_camera_optical_frame
  # world_frame: world       # the frame of surface_z
  # gripper_action: gripper_controller/gripper_cmd  # control_msgs/GripperCommand action
  # servo_enable_service: servo_node/enable  # switched off while a goal runs; "" = none
  # image_transport: raw     # raw: wrist_camera/image_raw; compressed: wrist_camera/image_raw/compressed
  # retry_backoff: 0.1       # [m] nothing in view: back off along the optical axis once and look again
  # object_centre_height: 0.02  # [m] a lying object's centre above the table (distance from the table plane)
  # default_depth: 0.25      # [m] camera-to-object distance when the pose or the table is unknown
  # grasp_depth: 0.055       # [m] camera-to-object distance at which the fingers close
  # table_margin: 0.002      # [m] the gripper stays this far above the table in the final approach
  # pregrasp_speed: 0.2      # [m/s] Cartesian moves: back off and top-down pre-grasp
  # insert_speed: 0.15       # [m/s] the final approach
  # lift_speed: 0.1          # [m/s]
  # lift_height: 0.1         # [m] LIFT raises the gripper this far
  # lift_success: 0.8        # VERIFY: the camera rose at least this share of lift_height (tf)
  # hold_min_gap: 0.002      # [m] the gripper stalled wider than this: it holds the object
  # servo_gain: 2.5          # ViSP vpServo gain (lambda), the servo's defaults (ServoConfig)
  # servo_max_linear: 0.15   # [m/s] twist caps
  # servo_max_angular: 0.5   # [rad/s]
  # servo_position_tolerance: 0.003  # [m, normalized features] converged below this error
  # servo_max_steps: 60      # SERVO gives up after this many steps
  # lost_frames: 5           # target missing this many frames in a row: abort, zero twist
  # servo_border: 0.05       # a target reaching this share of the short side from the border: aim farther back
  # servo_twist_hold: 0.2    # [s] the last servo twist is kept until this long after its frame was taken
  # stale_after: 0.5         # [s] a frame older than this is not used
  # stale_timeout: 2.0       # [s] no fresh frame for this long: abort
  # target_max_range: 0.45   # [m] targets only where a pixel's ray meets the table this close
  # refine_frames: 5         # the second look from above after a tilted view
  # centre_before_turn: true # an object that would cross the border as the wrist turns is centred first
  # wrist_margin: 0.2        # [rad] wrist targets stay this far inside wrist_3's limits (the bridge refuses closer)
  # timeout_orient: 15.0     # [s] per-stage limits (ORIENT's clock stops while it waits for frames)
  # timeout_servo: 20.0
  # timeout_grasp: 15.0
  # timeout_lift: 10.0
  # timeout_verify: 3.0
