<!-- Teleoperation with automatic wrist control on the simulated UR10: the user drives the camera
     (joystick, keyboard or gaze), FastOrient runs on every wrist frame and auto_wrist_node turns
     the wrist to the object in view; the grasp button (or a gaze dwell) starts the grasp
     supervisor from where the camera is, on the object in view. Everything moves through the
     robot interface (arm_bridge_node -> joint velocities), as on a real arm (bringup_ur.launch).
       bringup_sim.launch     sim_node, robot_state_publisher, arm_bridge_node, fastorient_node
                              (ns fastorient), servo_node, grasp_supervisor (action /grasp)
       auto_wrist_node        (name auto_wrist) /fastorient/orientation + joint_states ->
                              /wrist_command; /auto_wrist/state; toggled on /auto_wrist/enable
       input:=joy             joy_node + teleop_node (ns teleop; pad layout $(arg joy_config))
       input:=keyboard        teleop_node with the keyboard layout; run the keyboard in a terminal:
                              rosrun fastorient keyboard_teleop joy:=/teleop/joy auto_wrist/enable:=/auto_wrist/enable
                              (or give keyboard_terminal:="xterm -e" to open one)
       input:=gaze            gaze_node (Pupil Capture's network API on pupil_host:pupil_port) +
                              gaze_teleop_node (ns gaze): look at an object, the camera goes above
                              it, a dwell grasps it; gaze_user:=true runs the simulated user
     roslaunch fastorient bringup_teleop_sim.launch object:=banana background:=desk
     roslaunch fastorient bringup_teleop_sim.launch input:=keyboard auto_wrist:=false
     roslaunch fastorient bringup_teleop_sim.launch input:=gaze gaze_user:=true extra_objects:="red_bottle 0.66 0.18 -0.5" -->
<launch>
  <arg name="input" default="joy" doc="joy, keyboard or gaze: who drives the camera"/>
  <arg name="auto_wrist" default="true" doc="automatic wrist control at start (the toggle button/key switches it)"/>
  <arg name="object" default="banana" doc="banana, orange, red_bottle, blue_mug, red_tool, pen, ..."/>
  <arg name="background" default="beige" doc="beige, white, dark, desk, open_lab"/>
  <arg name="approach" default="top" doc="top, lateral, angulated, variable: where the camera starts"/>
  <arg name="yaw" default="seed" doc="[rad] object yaw; seed (or empty) = drawn from the seed"/>
  <arg name="seed" default="0" doc="places the object and the clutter"/>
  <arg name="mode" default="improved" doc="FastOrient mode: improved or paper"/>
  <arg name="gui" default="false" doc="PyBullet's own window"/>
  <arg name="real_time_factor" default="1.0" doc="physics speed; 0 = as fast as possible"/>
  <arg name="table_height" default="0.74" doc="[m] the table top's z in the world frame"/>
  <arg name="grasp_timeout" default="60" doc="[s] whole-grasp limit"/>
  <arg name="evaluation_services" default="true" doc="sim_node's simulator-only services; false = only what a real arm offers"/>
  <arg name="auto_wrist_config" default="$(find fastorient)/config/auto_wrist.yaml" doc="auto_wrist_node parameters"/>
  <arg name="joy_device" default="first" doc="input:=joy: /dev/input/eventN, jsN, a name substring, first = the first gamepad"/>
  <arg name="joy_config" default="xbox" doc="input:=joy: pad layout, config/pads/NAME.yaml (xbox, ps4, ps3, f710)"/>
  <arg name="keyboard_terminal" default="none" doc="input:=keyboard: a launch-prefix that opens a terminal (e.g. 'xterm -e'); none = run keyboard_teleop yourself"/>
  <arg name="debug" default="false" doc="image_view windows on the wrist camera and FastOrient's overlay"/>
  <arg name="extra_objects" default="none" doc="more objects on the table: 'name x y [yaw]; ...' (world m, rad); none = only the target"/>
  <arg name="gaze_user" default="false" doc="input:=gaze: the simulated gaze user in sim_node (markers, head camera, a Pupil Capture stand-in on pupil_port)"/>
  <arg name="pupil_port" default="50020" doc="input:=gaze: Pupil Remote's port on pupil_host (the stand-in's with gaze_user)"/>
  <arg name="pupil_host" default="127.0.0.1" doc="input:=gaze: the computer running Pupil Capture"/>
  <arg name="confirm" default="dwell" doc="input:=gaze: dwell, double_blink or button starts the grasp"/>

  <include file="$(find fastorient)/launch_xml/bringup_sim.launch">
    <arg name="object" value="$(arg object)"/>
    <arg name="background" value="$(arg background)"/>
    <arg name="approach" value="$(arg approach)"/>
    <arg name="yaw" value="$(arg yaw)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="table_height" value="$(arg table_height)"/>
    <arg name="grasp_timeout" value="$(arg grasp_timeout)"/>
    <arg name="evaluation_services" value="$(arg evaluation_services)"/>
    <arg name="debug" value="$(arg debug)"/>
    <arg name="extra_objects" value="$(arg extra_objects)"/>
    <arg name="gaze_user" value="$(arg gaze_user)"/>
    <arg name="gaze_user_port" value="$(arg pupil_port)"/>
  </include>

  <node pkg="fastorient" type="auto_wrist_node" name="auto_wrist" output="screen">
    <rosparam command="load" file="$(arg auto_wrist_config)"/>
    <param name="enabled" value="$(arg auto_wrist)"/>
    <param name="surface_z" value="$(arg table_height)" type="double"/>
    <remap from="orientation" to="/fastorient/orientation"/>
    <remap from="camera_info" to="/wrist_camera/camera_info"/>
    <remap from="grasp_status" to="/grasp/status"/>
  </node>

  <!-- joystick or keyboard: the same teleop_node, with the pad's or the keyboard's layout -->
  <include if="$(eval input in ('joy', 'keyboard'))" file="$(find fastorient)/launch_xml/teleop_joy.launch">
    <arg name="ns" value="teleop"/>
    <arg name="joy_config" value="$(eval 'keyboard' if input == 'keyboard' else joy_config)"/>
    <arg name="device" value="$(arg joy_device)"/>
    <arg name="auto_wrist" value="$(arg auto_wrist)"/>
    <arg name="keyboard_terminal" value="$(arg keyboard_terminal)"/>
  </include>

  <include if="$(eval input == 'gaze')" file="$(find fastorient)/launch_xml/gaze.launch">
    <arg name="pupil_remote" value="tcp://$(arg pupil_host):$(arg pupil_port)"/>
    <arg name="confirm" value="$(arg confirm)"/>
  </include>
</launch>
