<!-- The whole automatic grasp in simulation, with the nodes a real arm runs (bringup_ur.launch)
     and sim_node in the place of ur_robot_driver, the gripper driver and the webcam:
       sim_node               PyBullet UR10 + gripper + wrist camera: joint_states,
                              joint_group_vel_controller/command, gripper_controller/gripper_cmd
                              (control_msgs/GripperCommand), wrist_camera/*, tf world -> base_link
                              and world -> target_object (truth, for scoring only); with
                              evaluation_services: reset_scene, get_ground_truth, hide_object, stop,
                              step, motion (the evaluation's scripted approach)
       robot_state_publisher  robot_description (urdf/ur10_gripper.urdf) + joint_states -> tf
       arm_bridge_node        camera_twist, wrist_command -> joint velocities (damped least squares)
       fastorient_node        (namespace fastorient) on wrist_camera/image_raw
       servo_node             ViSP moment servo (off until servo_node/enable)
       grasp_supervisor       the `grasp` action: ORIENT -> SERVO -> GRASP -> LIFT -> VERIFY from
                              wherever the camera is, through the robot interface only
     roslaunch fastorient bringup_sim.launch object:=red_bottle background:=white approach:=angulated
     then: rostopic pub -1 /grasp/goal fastorient/GraspActionGoal '{}'   (or an actionlib client) -->
<launch>
  <arg name="object" default="banana" doc="banana, orange, red_bottle, blue_mug, red_tool, pen, ..."/>
  <arg name="background" default="beige" doc="beige, white, dark, desk, open_lab"/>
  <arg name="approach" default="top" doc="top, lateral, angulated, variable: where the camera starts (35 cm out)"/>
  <arg name="yaw" default="seed" doc="[rad] object yaw; seed (or empty) = drawn from the seed"/>
  <arg name="seed" default="0" doc="places the object and the clutter"/>
  <arg name="gui" default="false" doc="PyBullet's own window (TinyRenderer for the camera)"/>
  <arg name="real_time_factor" default="1.0" doc="physics speed; 0 = as fast as possible"/>
  <arg name="camera_rate" default="15" doc="[Hz] wrist camera in simulated time"/>
  <arg name="evaluation_services" default="true"
       doc="sim_node's simulator-only services (reset, truth, hide, step, motion); false = only what a real arm offers"/>
  <arg name="table_height" default="0.74" doc="[m] the table top's z in the world frame (the simulated table's)"/>
  <arg name="mode" default="improved" doc="FastOrient mode: improved or paper"/>
  <arg name="config" default="$(find fastorient)/config/fastorient.yaml" doc="FastOrient parameters"/>
  <arg name="sim_config" default="$(find fastorient)/config/sim.yaml" doc="sim_node and grasp_supervisor parameters"/>
  <arg name="bridge_config" default="$(find fastorient)/config/arm_bridge.yaml" doc="arm_bridge_node parameters"/>
  <arg name="grasp_timeout" default="60" doc="[s] whole-grasp limit"/>
  <arg name="teleop" default="false" doc="also start joystick teleoperation (teleop_joy.launch)"/>
  <arg name="joy_device" default="first" doc="with teleop: /dev/input/eventN, jsN, a name substring, first (or empty) = the first gamepad"/>
  <arg name="debug" default="false" doc="image_view windows on the wrist camera and FastOrient's overlay"/>
  <arg name="sim_required" default="true"
       doc="stop every node when sim_node dies (a running grasp ends aborted first); false: the others stay up and a running grasp aborts, camera stale"/>
  <arg name="fastorient_respawn" default="true" doc="restart fastorient_node if it dies"/>
  <arg name="servo_respawn" default="true" doc="restart servo_node if it dies (it comes back disabled)"/>
  <arg name="supervisor_respawn" default="true"
       doc="restart grasp_supervisor if it dies (it comes back idle; a goal it was running is lost, and arm_bridge_node's watchdog has stopped the arm)"/>
  <arg name="respawn_delay" default="1.0" doc="[s] wait before restarting a node"/>
  <arg name="supervisor_image" default="wrist_camera/image_raw"
       doc="the image topic grasp_supervisor reads (the wrist camera's; a relay, a rectifier or a test in between)"/>
  <arg name="extra_objects" default="none" doc="more objects on the table: 'name x y [yaw]; ...' (world m, rad), tf extra_object_N; none (or empty) = only the target"/>
  <arg name="gaze_user" default="false" doc="the simulated gaze user: surface markers, head camera, a Pupil Capture stand-in"/>
  <arg name="gaze_user_port" default="50020" doc="with gaze_user: Pupil Remote port of the stand-in"/>

  <rosparam command="load" file="$(arg sim_config)"/>
  <param name="robot_description" textfile="$(find fastorient)/urdf/ur10_gripper.urdf"/>

  <node pkg="fastorient" type="sim_node" name="sim_node" output="screen" required="$(arg sim_required)">
    <param name="object" value="$(arg object)"/>
    <param name="background" value="$(arg background)"/>
    <param name="approach" value="$(arg approach)"/>
    <param name="yaw" value="$(eval '' if yaw in ('', 'seed') else yaw)" type="str"/>
    <param name="seed" value="$(arg seed)" type="int"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)" type="double"/>
    <param name="camera_rate" value="$(arg camera_rate)" type="double"/>
    <param name="evaluation_services" value="$(arg evaluation_services)"/>
    <param name="extra_objects" value="$(eval '' if extra_objects in ('', 'none') else extra_objects)" type="str"/>
    <param name="gaze_user" value="$(arg gaze_user)"/>
    <param name="gaze_user_port" value="$(arg gaze_user_port)" type="int"/>
  </node>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <param name="publish_frequency" value="50.0"/>
  </node>

  <node pkg="fastorient" type="arm_bridge_node" name="arm_bridge_node" output="screen">
    <rosparam command="load" file="$(arg bridge_config)"/>
  </node>

  <include file="$(find fastorient)/launch_xml/fastorient.launch">
    <arg name="ns" value="fastorient"/>
    <arg name="image" value="/wrist_camera/image_raw"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="respawn" value="$(arg fastorient_respawn)"/>
    <arg name="respawn_delay" value="$(arg respawn_delay)"/>
  </include>

  <node pkg="fastorient" type="servo_node" name="servo_node" output="screen"
        respawn="$(arg servo_respawn)" respawn_delay="$(arg respawn_delay)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="enabled" value="false"/>
  </node>

  <node pkg="fastorient" type="grasp_supervisor" name="grasp_supervisor" output="screen"
        respawn="$(arg supervisor_respawn)" respawn_delay="$(arg respawn_delay)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="timeout" value="$(arg grasp_timeout)" type="double"/>
    <param name="surface_z" value="$(arg table_height)" type="double"/>
    <param name="servo_enable_service" value="servo_node/enable"/>
    <remap from="wrist_camera/image_raw" to="$(arg supervisor_image)"/>
  </node>

  <include if="$(arg teleop)" file="$(find fastorient)/launch_xml/teleop_joy.launch">
    <arg name="device" value="$(arg joy_device)"/>
  </include>

  <group if="$(arg debug)">
    <node pkg="image_view" type="image_view" name="wrist_view">
      <remap from="image" to="wrist_camera/image_raw"/>
    </node>
    <node pkg="image_view" type="image_view" name="overlay_view">
      <remap from="image" to="fastorient/debug_image"/>
    </node>
  </group>
</launch>
