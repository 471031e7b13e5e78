<!-- camera_node alone: frames -> <camera>/image_raw, <camera>/image_raw/compressed and
     <camera>/camera_info; service <camera>/set_camera_info (cameracalibrator.py's commit).
     roslaunch fastorient camera.launch source:=/dev/video0
     roslaunch fastorient camera.launch source:=/path/to/images rate:=15 -->
<launch>
  <arg name="source" default="0" doc="V4L2 device (0, /dev/video0), video file, image folder or glob"/>
  <arg name="camera" default="camera" doc="namespace of the camera's topics"/>
  <arg name="calibration_file" default="$(find fastorient)/config/ps3eye_640x480.yaml"
       doc="calibration: a path or a camera_info_url (file://, package://, ${NAME}, ${ROS_HOME}); set_camera_info writes here (default: nominal PS3 Eye at 640x480)"/>
  <arg name="camera_name" default="$(arg camera)" doc="the camera's name (${NAME} in the calibration URL; letters, digits, _)"/>
  <arg name="compressed_format" default="jpeg" doc="image_raw/compressed codec: jpeg, png or none (encoded only while subscribed)"/>
  <arg name="jpeg_quality" default="80" doc="JPEG quality 1..100 of image_raw/compressed"/>
  <arg name="rate" default="0" doc="publish rate [Hz]; 0 = native (device pace, video fps, 30 for images)"/>
  <arg name="loop" default="true" doc="restart files and folders at their end"/>
  <arg name="frame_id" default="camera_optical_frame" doc="frame_id of the images (the camera's optical frame)"/>
  <arg name="encoding" default="rgb8" doc="rgb8 or bgr8"/>
  <arg name="width" default="640" doc="mode asked from a device"/>
  <arg name="height" default="480" doc="mode asked from a device"/>
  <arg name="fps" default="60" doc="frame rate asked from a device"/>
  <arg name="respawn" default="true" doc="restart camera_node if it dies (it holds no state; a lost device is retried by the node itself)"/>
  <arg name="respawn_delay" default="1.0" doc="[s] wait before restarting it"/>

  <group ns="$(arg camera)">
    <node pkg="fastorient" type="camera_node" name="camera_node" output="screen" required="false"
          respawn="$(arg respawn)" respawn_delay="$(arg respawn_delay)">
      <param name="source" value="$(arg source)" type="str"/>
      <param name="calibration_file" value="$(arg calibration_file)"/>
      <param name="camera_name" value="$(arg camera_name)"/>
      <param name="compressed_format" value="$(arg compressed_format)"/>
      <param name="jpeg_quality" value="$(arg jpeg_quality)" type="int"/>
      <param name="rate" value="$(arg rate)" type="double"/>
      <param name="loop" value="$(arg loop)"/>
      <param name="frame_id" value="$(arg frame_id)"/>
      <param name="encoding" value="$(arg encoding)"/>
      <param name="width" value="$(arg width)"/>
      <param name="height" value="$(arg height)"/>
      <param name="fps" value="$(arg fps)" type="double"/>
    </node>
  </group>
</launch>
