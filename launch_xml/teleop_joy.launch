<!-- Gamepad teleoperation with automatic wrist control: joy_node (evdev) + teleop_node.
     The user moves the camera (deadman + sticks) and presses grasp; the grasp supervisor's
     `grasp` action and FastOrient decide the wrist.
     Publishes <ns>/joy, <ns>/camera_twist (remapped to $(arg camera_twist)); uses the action
     $(arg grasp_action).
       roslaunch fastorient teleop_joy.launch device:=/dev/input/event5
       roslaunch fastorient teleop_joy.launch use_gaze:=true gaze:=/tracker/gaze -->
<launch>
  <arg name="ns" default="teleop" doc="namespace of joy_node and teleop_node"/>
  <arg name="device" default="" doc="/dev/input/eventN, /dev/input/jsN, a device-name substring, or '' = first gamepad"/>
  <arg name="deadzone" default="0.05" doc="joy_node's deadzone"/>
  <arg name="autorepeat_rate" default="20.0" doc="[Hz] joy_node republishes this often (must beat 1/timeout)"/>
  <arg name="config" default="$(find fastorient)/config/teleop_joy.yaml" doc="teleop_node's parameters"/>
  <arg name="enable_button" default="4" doc="deadman button index"/>
  <arg name="enable_turbo_button" default="5" doc="turbo deadman index, -1 = none"/>
  <arg name="grasp_button" default="0" doc="button index that sends a grasp goal"/>
  <arg name="cancel_button" default="1" doc="button index that cancels the grasp"/>
  <arg name="scale_x" default="-0.05" doc="[m/s] camera x (right) at full deflection"/>
  <arg name="scale_y" default="-0.05" doc="[m/s] camera y (down)"/>
  <arg name="scale_z" default="0.05" doc="[m/s] camera z (forward)"/>
  <arg name="camera_twist" default="/camera_twist" doc="where arm_bridge_node reads camera twists"/>
  <arg name="grasp_action" default="/grasp" doc="the grasp supervisor's action"/>
  <arg name="use_gaze" default="false" doc="also steer by gaze (dwell = grasp)"/>
  <arg name="gaze" default="/gaze" doc="gaze topic (geometry_msgs/PointStamped)"/>
  <arg name="camera_info" default="/wrist_camera/camera_info" doc="the wrist camera's CameraInfo (image size for gaze)"/>
  <arg name="gaze_dwell_time" default="1.5" doc="[s] gaze dwell that requests a grasp"/>

  <group ns="$(arg ns)">
    <node pkg="fastorient" type="joy_node" name="joy_node" output="screen" respawn="true">
      <param name="device" value="$(arg device)"/>
      <param name="deadzone" value="$(arg deadzone)" type="double"/>
      <param name="autorepeat_rate" value="$(arg autorepeat_rate)" type="double"/>
      <param name="coalesce_interval" value="0.001" type="double"/>
    </node>

    <node pkg="fastorient" type="teleop_node" name="teleop_node" output="screen">
      <rosparam command="load" file="$(arg config)"/>
      <param name="enable_button" value="$(arg enable_button)" type="int"/>
      <param name="enable_turbo_button" value="$(arg enable_turbo_button)" type="int"/>
      <param name="grasp_button" value="$(arg grasp_button)" type="int"/>
      <param name="cancel_button" value="$(arg cancel_button)" type="int"/>
      <param name="scale_linear/x" value="$(arg scale_x)" type="double"/>
      <param name="scale_linear/y" value="$(arg scale_y)" type="double"/>
      <param name="scale_linear/z" value="$(arg scale_z)" type="double"/>
      <param name="grasp_action" value="$(arg grasp_action)"/>
      <remap from="camera_twist" to="$(arg camera_twist)"/>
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
