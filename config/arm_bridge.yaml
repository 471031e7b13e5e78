# The arm bridge on a real UR arm (ur_robot_driver): camera twists and wrist targets in, joint
# velocities on joint_group_vel_controller/command out (fastorient.ros.arm_bridge_node). Load it
# into the node's private namespace; uncomment a line to change it. The values shown are the
# defaults.

arm_bridge_node:
  rate: 100.0                # [Hz] joint velocity commands (a rospy.Timer)
  # robot_description: robot_description  # name of the parameter with the URDF XML; unset:
  #                          # the package's urdf/ur10_gripper.urdf, with a warning
  # base_frame: base_link    # root of the kinematic chain (the velocities are solved in it)
  # camera_frame: wrist_camera_optical_frame  # tip of the chain; twists stamped in it or ""
  # joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
  # joint_states_timeout: 0.2  # [s] no fresh joint_states for this long: zero, stop
  # twist_timeout: 0.1       # [s] no fresh twist for this long: zero, stop (the wrist target too)
  # damping: 0.01            # damped least squares lambda (J's singular values: m and rad)
  # max_linear: 0.25         # [m/s] twists with a faster linear part are refused, stop
  # max_angular: 1.0         # [rad/s] twists with a faster angular part are refused, stop
  # velocity_scale: 0.5      # fraction of the URDF joint velocity limits used (uniform scaling)
  # joint_margin: 0.1        # [rad] this close to a position limit: no motion toward it
  # singularity_threshold: 0.02  # smallest singular value of J: below it motion toward the
  #                          # singularity stops, below twice it is slowed
  # workspace_min: [-1.3, -1.3, -0.2]  # [m] box for the camera origin in base_frame (x y z);
  # workspace_max: [1.3, 1.3, 1.4]     # [m] motion out of it is removed; set it for the cell
  # wrist_gain: 4.0          # [1/s] wrist_3 speed = gain * error toward a wrist_command target
  # wrist_max_speed: 1.0     # [rad/s] at most (<= the URDF wrist_3 limit)
  # wrist_tolerance: 0.01    # [rad] the target counts as reached within this
