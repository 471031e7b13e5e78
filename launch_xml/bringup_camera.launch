<!-- A real webcam -> FastOrient, all under namespace <ns>:
       <ns>/camera/image_raw, <ns>/camera/camera_info   (camera_node)
       <ns>/orientation, <ns>/debug_image, <ns>/estimate (fastorient_node)
     roslaunch fastorient bringup_camera.launch device:=/dev/video0 debug_view:=true
     debug_view needs image_view (Debian: apt install ros-image-view; not installed by
     make setup, which stays headless); it is off by default. -->
<launch>
  <arg name="ns" default="wrist" doc="namespace of everything this file starts"/>
  <arg name="device" default="/dev/video0" doc="V4L2 device (or any camera_node source)"/>
  <arg name="calibration_file" default="$(find fastorient)/config/ps3eye_640x480.yaml" doc="ROS camera-calibration YAML (default: nominal PS3 Eye at 640x480)"/>
  <arg name="rate" default="0" doc="[Hz]; 0 = the camera's own pace"/>
  <arg name="fps" default="60" doc="frame rate asked from the camera"/>
  <arg name="mode" default="improved" doc="FastOrient mode: improved or paper"/>
  <arg name="config" default="$(find fastorient)/config/fastorient.yaml" doc="fastorient_node parameters (YAML)"/>
  <arg name="debug_view" default="false" doc="show debug_image with image_view"/>
  <arg name="camera_respawn" default="true" doc="restart camera_node if it dies"/>
  <arg name="fastorient_respawn" default="true" doc="restart fastorient_node if it dies"/>
  <arg name="respawn_delay" default="1.0" doc="[s] wait before restarting a node"/>

  <group ns="$(arg ns)">
    <include file="$(find fastorient)/launch_xml/camera.launch">
      <arg name="camera" value="camera"/>
      <arg name="source" value="$(arg device)"/>
      <arg name="calibration_file" value="$(arg calibration_file)"/>
      <arg name="rate" value="$(arg rate)"/>
      <arg name="fps" value="$(arg fps)"/>
      <arg name="respawn" value="$(arg camera_respawn)"/>
      <arg name="respawn_delay" value="$(arg respawn_delay)"/>
    </include>

    <node pkg="fastorient" type="fastorient_node" name="fastorient_node" output="screen"
          respawn="$(arg fastorient_respawn)" respawn_delay="$(arg respawn_delay)">
      <rosparam command="load" file="$(arg config)"/>
      <param name="mode" value="$(arg mode)"/>
      <remap from="image_raw" to="camera/image_raw"/>
    </node>

    <group if="$(arg debug_view)">
      <node pkg="image_view" type="image_view" name="debug_view">
        <remap from="image" to="debug_image"/>
      </node>
    </group>
  </group>
</launch>
