<!-- Gamepad (or keyboard) teleoperation with automatic wrist control: joy_node (evdev) +
     teleop_node. The user moves the camera (deadman + sticks), toggles automatic wrist control
     (auto_wrist_node follows $(arg auto_wrist_enable)) or, with it off, turns the wrist with two
     buttons, and presses grasp: the grasp supervisor's `grasp` action grasps the object in view
     (FastOrient's $(arg orientation)); with nothing in view the button is refused.
     teleop_node loads config/teleop_joy.yaml (common settings), then config/pads/$(arg joy_config).yaml
     (the pad's layout: xbox, ps4, ps3, f710, keyboard; see each file's comments).
     Publishes <ns>/joy, camera_twist (remapped to $(arg camera_twist)), auto_wrist/enable
     (remapped to $(arg auto_wrist_enable)); uses the action $(arg grasp_action).
       roslaunch fastorient teleop_joy.launch joy_config:=ps4 device:=/dev/input/js0
       roslaunch fastorient teleop_joy.launch joy_config:=keyboard keyboard_terminal:="xterm -e"
       roslaunch fastorient teleop_joy.launch joy_config:=keyboard   (then, in a terminal:
                rosrun fastorient keyboard_teleop joy:=/teleop/joy auto_wrist/enable:=/auto_wrist/enable)
       roslaunch fastorient teleop_joy.launch use_gaze:=true gaze:=/tracker/gaze
     roslaunch's ros-args option lists every argument with its doc. -->
<launch>
  <arg name="ns" default="teleop" doc="namespace of joy_node and teleop_node"/>
  <arg name="joy_config" default="xbox" doc="pad layout, config/pads/NAME.yaml: xbox, ps4, ps3, f710, or keyboard (keyboard_teleop's virtual pad; joy_node is not started)"/>
  <arg name="device" default="first" doc="joy_node's ~dev: /dev/input/eventN, /dev/input/jsN, a device-name substring, or first (also '') = the first gamepad found"/>
  <arg name="deadzone" default="0.05" doc="joy_node's deadzone"/>
  <arg name="autorepeat_rate" default="20.0" doc="[Hz] joy_node republishes this often (must beat 1 / teleop_node's ~timeout)"/>
  <arg name="joy_respawn" default="true" doc="respawn joy_node if it dies (it also survives a missing or unplugged pad by itself)"/>
  <arg name="teleop_respawn" default="false" doc="respawn teleop_node if it dies (default false: a crash stays visible, the arm stops by arm_bridge's twist watchdog; a restarted node starts again from auto_wrist and cannot cancel a grasp goal its predecessor sent)"/>
  <arg name="respawn_delay" default="1.0" doc="[s] wait before a respawn (joy_node, teleop_node)"/>
  <arg name="config" default="$(find fastorient)/config/teleop_joy.yaml" doc="teleop_node's common parameters"/>
  <arg name="pad_config" default="$(find fastorient)/config/pads/$(arg joy_config).yaml" doc="teleop_node's pad layout file (default from joy_config)"/>
  <arg name="auto_wrist" default="true" doc="automatic wrist control at start (teleop_node's ~auto_wrist, published on auto_wrist_enable)"/>
  <arg name="enable_button" default="pad" doc="deadman button index; pad = the pad file's"/>
  <arg name="enable_turbo_button" default="pad" doc="turbo deadman index, -1 = none; pad = the pad file's"/>
  <arg name="grasp_button" default="pad" doc="grasp button index; pad = the pad file's"/>
  <arg name="cancel_button" default="pad" doc="cancel button index; pad = the pad file's"/>
  <arg name="scale_x" default="config" doc="[m/s] camera x (right) at full deflection; config = teleop_joy.yaml's"/>
  <arg name="scale_y" default="config" doc="[m/s] camera y (down); config = teleop_joy.yaml's"/>
  <arg name="scale_z" default="config" doc="[m/s] camera z (forward); config = teleop_joy.yaml's"/>
  <arg name="camera_twist" default="/camera_twist" doc="where arm_bridge_node reads camera twists"/>
  <arg name="grasp_action" default="/grasp" doc="the grasp supervisor's action"/>
  <arg name="orientation" default="/fastorient/orientation" doc="FastOrient's result on the wrist camera (fastorient/Orientation): the grasp button needs an object in view"/>
  <arg name="auto_wrist_enable" default="/auto_wrist/enable" doc="where teleop_node publishes the automatic-wrist toggle (std_msgs/Bool, latched)"/>
  <arg name="keyboard_terminal" default="none" doc="joy_config:=keyboard: a launch-prefix opening a terminal for keyboard_teleop (e.g. 'xterm -e'); none = run it yourself in a terminal"/>
  <arg name="use_gaze" default="false" doc="also steer by gaze (dwell = grasp)"/>
  <arg name="gaze" default="/gaze" doc="gaze topic (geometry_msgs/PointStamped)"/>
  <arg name="camera_info" default="/wrist_camera/camera_info" doc="the wrist camera's CameraInfo (image size for gaze)"/>
  <arg name="gaze_dwell_time" default="1.5" doc="[s] gaze dwell that requests a grasp"/>

  <group ns="$(arg ns)">
    <node unless="$(eval joy_config == 'keyboard')" pkg="fastorient" type="joy_node" name="joy_node"
          output="screen" respawn="$(arg joy_respawn)" respawn_delay="$(arg respawn_delay)">
      <param name="dev" value="$(eval '' if device in ('', 'first') else device)" type="str"/>
      <param name="deadzone" value="$(arg deadzone)" type="double"/>
      <param name="autorepeat_rate" value="$(arg autorepeat_rate)" type="double"/>
      <param name="coalesce_interval" value="0.001" type="double"/>
    </node>

    <node if="$(eval joy_config == 'keyboard' and keyboard_terminal not in ('', 'none'))" pkg="fastorient"
          type="keyboard_teleop" name="keyboard_teleop" output="screen" launch-prefix="$(arg keyboard_terminal)">
      <remap from="auto_wrist/enable" to="$(arg auto_wrist_enable)"/>
    </node>

    <node pkg="fastorient" type="teleop_node" name="teleop_node" output="screen" respawn="$(arg teleop_respawn)"
          respawn_delay="$(arg respawn_delay)">
      <rosparam command="load" file="$(arg config)"/>
      <rosparam command="load" file="$(arg pad_config)"/>
      <param name="auto_wrist" value="$(arg auto_wrist)" type="bool"/>
      <param if="$(eval enable_button not in ('', 'pad'))" name="enable_button" value="$(arg enable_button)" type="int"/>
      <param if="$(eval enable_turbo_button not in ('', 'pad'))" name="enable_turbo_button" value="$(arg enable_turbo_button)" type="int"/>
      <param if="$(eval grasp_button not in ('', 'pad'))" name="grasp_button" value="$(arg grasp_button)" type="int"/>
      <param if="$(eval cancel_button not in ('', 'pad'))" name="cancel_button" value="$(arg cancel_button)" type="int"/>
      <param if="$(eval scale_x not in ('', 'config'))" name="scale_linear/x" value="$(arg scale_x)" type="double"/>
      <param if="$(eval scale_y not in ('', 'config'))" name="scale_linear/y" value="$(arg scale_y)" type="double"/>
      <param if="$(eval scale_z not in ('', 'config'))" name="scale_linear/z" value="$(arg scale_z)" type="double"/>
      <param name="grasp_action" value="$(arg grasp_action)"/>
      <remap from="camera_twist" to="$(arg camera_twist)"/>
      <remap from="orientation" to="$(arg orientation)"/>
      <remap from="auto_wrist/enable" to="$(arg auto_wrist_enable)"/>
      <remap from="gaze" to="$(arg gaze)"/>
      <remap from="camera_info" to="$(arg camera_info)"/>
    </node>

    <!-- Gaze: switched on in teleop_node's namespace only when asked for. -->
    <group if="$(arg use_gaze)">
      <param name="teleop_node/use_gaze" value="true"/>
      <param name="teleop_node/gaze_dwell_time" value="$(arg gaze_dwell_time)" type="double"/>
    </group>
  </group>
</launch>
