# auto_wrist_node's private parameters: automatic wrist control while the user drives
# (fastorient.ros.auto_wrist_node; the rules: fastorient.teleop.auto_wrist). Load it inside the
# node's tag. The values shown are the defaults; radians, seconds, metres.
#
# FastOrient's gripper angle on every wrist frame -> a wrist_3 axis (with the wrist angle at the
# frame's stamp) -> axial median of the last `window` frames -> wrist_command set-points toward it.

enabled: true            # initial state; teleop_node's toggle button publishes auto_wrist/enable
rate: 20.0               # [Hz] wrist_command set-points and ~state
wrist_joint: wrist_3_joint
# robot_description: robot_description  # the URDF; wrist_3's limits (less the bridge's
#                        # joint_margin) bound every target
# base_frame: base_link
# camera_frame: wrist_camera_optical_frame
world_frame: world       # the frame of surface_z
# surface_z: 0.74        # [m] table top z: enables freeze_distance (the launch sets it); NaN = off
grasp_status_timeout: 2.0  # [s] the grasp action's status silent this long after a goal: unpause
joint_tolerance: 0.1     # [s] a frame needs a wrist_3 sample this close to its stamp

window: 5                # frames in the axial median (15 Hz camera: a third of a second)
deadband: 0.05236        # [rad] (3 deg) start turning when the error exceeds this
settle_band: 0.01745     # [rad] (1 deg) stop turning once within this
max_rate: 0.8            # [rad/s] the set-point's speed (the bridge caps wrist_3 at 1 rad/s)
max_lead: 0.3            # [rad] the set-point stays within this of the measured wrist
max_frame_age: 0.5       # [s] no FastOrient result for this long: hold still
switch_distance: 0.2     # centroid jump (fraction of the image width) = another object
switch_frames: 3         # frames the other object must persist before it is followed
lost_frames: 5           # not-found frames in a row that forget the tracked object
freeze_distance: 0.15    # [m] camera closer than this to the object: freeze; 0 = off
freeze_fill: 0.35        # object mask over this fraction of the image: freeze
freeze_span: 0.95        # bounding box over this fraction of the image width or height: freeze
freeze_margin: 0.15      # unfreeze only this fraction beyond the freeze limits
image_sign: 1.0          # +1: turning wrist_3 positively turns the image counter-clockwise
