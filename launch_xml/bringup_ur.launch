<!-- The automatic grasp on a real UR arm with a USB webcam between the gripper's fingers.
     Start ur_robot_driver yourself first (it is not packaged in Debian), with its velocity
     controller active instead of the trajectory controller:
       roslaunch ur_robot_driver ur10_bringup.launch robot_ip:=... controllers:="joint_state_controller joint_group_vel_controller" stopped_controllers:="scaled_pos_joint_traj_controller"
     (or switch with rosservice call /controller_manager/switch_controller), and a gripper driver
     that offers control_msgs/GripperCommand on $(arg gripper_action). Then:
       roslaunch fastorient bringup_ur.launch device:=/dev/video0 table_height:=-0.02
     Nodes:
       camera_node            (namespace wrist_camera) the webcam: image_raw, camera_info
       fastorient_node        (namespace fastorient) orientation, debug_image, estimate
       robot_state_publisher  robot_description + joint_states -> tf (skip with load_description:=false
                              when the driver's launch already publishes the arm's tf)
       arm_bridge_node        camera_twist, wrist_command -> $(arg controller)/command
       grasp_supervisor       the `grasp` action through joint_states, tf, the bridge and the gripper
       teleop (optional)      joystick: drive the camera, press grasp -->
<launch>
  <arg name="camera" default="true" doc="start camera_node; false when wrist_camera/image_raw comes from elsewhere"/>
  <arg name="device" default="/dev/video0" doc="the wrist webcam (V4L2 device, or any camera_node source)"/>
  <arg name="calibration_file" default="$(find fastorient)/config/ps3eye_640x480.yaml"
       doc="the webcam's ROS camera-calibration YAML (calibrate yours with camera_calibration)"/>
  <arg name="fps" default="30" doc="frame rate asked from the webcam"/>
  <arg name="table_height" default="0.0" doc="[m] the table top's z in world_frame (measure it on your cell)"/>
  <arg name="world_frame" default="base_link" doc="the frame table_height is given in"/>
  <arg name="controller" default="joint_group_vel_controller" doc="ur_robot_driver's joint velocity controller"/>
  <arg name="gripper_action" default="gripper_controller/gripper_cmd" doc="the gripper driver's GripperCommand action"/>
  <arg name="load_description" default="true" doc="load robot_description and run robot_state_publisher"/>
  <arg name="description_file" default="$(find fastorient)/urdf/ur10_gripper.urdf"
       doc="URDF with the arm, the gripper and wrist_camera_optical_frame (the camera's pose on the flange)"/>
  <arg name="mode" default="improved" doc="FastOrient mode: improved or paper"/>
  <arg name="config" default="$(find fastorient)/config/fastorient.yaml" doc="FastOrient parameters"/>
  <arg name="bridge_config" default="$(find fastorient)/config/arm_bridge.yaml" doc="arm_bridge_node parameters"/>
  <arg name="grasp_timeout" default="60" doc="[s] whole-grasp limit"/>
  <arg name="teleop" default="false" doc="also start joystick teleoperation (teleop_joy.launch)"/>
  <arg name="joy_device" default="first" doc="with teleop: /dev/input/eventN, jsN, a name substring, first (or empty) = the first gamepad"/>
  <arg name="camera_respawn" default="true" doc="restart camera_node if it dies"/>
  <arg name="fastorient_respawn" default="true" doc="restart fastorient_node if it dies"/>
  <arg name="supervisor_respawn" default="true"
       doc="restart grasp_supervisor if it dies (it comes back idle; a goal it was running is lost, and arm_bridge_node's watchdog has stopped the arm)"/>
  <arg name="respawn_delay" default="1.0" doc="[s] wait before restarting a node"/>

  <group if="$(arg load_description)">
    <param name="robot_description" textfile="$(arg description_file)"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <param name="publish_frequency" value="50.0"/>
    </node>
  </group>

  <include if="$(arg camera)" file="$(find fastorient)/launch_xml/camera.launch">
    <arg name="camera" value="wrist_camera"/>
    <arg name="source" value="$(arg device)"/>
    <arg name="calibration_file" value="$(arg calibration_file)"/>
    <arg name="fps" value="$(arg fps)"/>
    <arg name="frame_id" value="wrist_camera_optical_frame"/>
    <arg name="respawn" value="$(arg camera_respawn)"/>
    <arg name="respawn_delay" value="$(arg respawn_delay)"/>
  </include>

  <include file="$(find fastorient)/launch_xml/fastorient.launch">
    <arg name="ns" value="fastorient"/>
    <arg name="image" value="/wrist_camera/image_raw"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="respawn" value="$(arg fastorient_respawn)"/>
    <arg name="respawn_delay" value="$(arg respawn_delay)"/>
  </include>

  <node pkg="fastorient" type="arm_bridge_node" name="arm_bridge_node" output="screen">
    <rosparam command="load" file="$(arg bridge_config)"/>
    <remap from="joint_group_vel_controller/command" to="$(arg controller)/command"/>
  </node>

  <node pkg="fastorient" type="grasp_supervisor" name="grasp_supervisor" output="screen"
        respawn="$(arg supervisor_respawn)" respawn_delay="$(arg respawn_delay)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="timeout" value="$(arg grasp_timeout)" type="double"/>
    <param name="surface_z" value="$(arg table_height)" type="double"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="gripper_action" value="$(arg gripper_action)"/>
    <param name="servo_enable_service" value=""/>
  </node>

  <include if="$(arg teleop)" file="$(find fastorient)/launch_xml/teleop_joy.launch">
    <arg name="device" value="$(arg joy_device)"/>
  </include>
</launch>
