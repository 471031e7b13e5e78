<!-- Gaze teleoperation: an eye tracker's gaze on the table surface moves the wrist camera above
     where the user looks; a confirm (dwell, double blink or button) on an object FastOrient sees
     at the image centre starts the grasp supervisor's `grasp` action.
       gaze_node          (ns gaze) Pupil Capture's network API (or LSL) -> gaze/gaze_point,
                          gaze/gaze_surface (raw), gaze/blink
       gaze_teleop_node   (ns gaze) gaze_point -> fixations -> $(arg camera_twist); goals on
                          $(arg grasp_action); gaze/gaze_teleop_node/state
     Needs the robot interface (bringup_sim.launch or bringup_ur.launch) and, for the wrist on the
     way, auto_wrist_node. With a real Pupil Core: Pupil Capture running, its Network API plugin
     on (Pupil Remote, port 50020) and a Surface Tracker surface named $(arg surface_name) whose
     corners are gaze_node's surface_corners (config/gaze.yaml, or surface_corners:=...).
       roslaunch fastorient gaze.launch pupil_remote:=tcp://192.168.1.20:50020
       roslaunch fastorient gaze.launch confirm:=button    (then: rostopic pub -1 /gaze/confirm std_msgs/Empty) -->
<launch>
  <arg name="ns" default="gaze" doc="namespace of gaze_node and gaze_teleop_node"/>
  <arg name="source" default="pupil" doc="pupil (Pupil Capture's network API) or lsl (a Gaze stream)"/>
  <arg name="pupil_remote" default="tcp://127.0.0.1:50020" doc="Pupil Remote's address (Pupil Capture's Network API plugin)"/>
  <arg name="surface_name" default="table" doc="the Surface Tracker's surface"/>
  <arg name="surface_corners" default="config"
       doc="[m] '[[x,y,z] x4]' world corners: bottom-left, bottom-right, top-right, top-left; config (or empty) = config/gaze.yaml's"/>
  <arg name="config" default="$(find fastorient)/config/gaze.yaml" doc="gaze_node and gaze_teleop_node parameters"/>
  <arg name="confirm" default="dwell" doc="dwell, double_blink or button: what starts the grasp"/>
  <arg name="dwell_time" default="1.5" doc="[s] with confirm:=dwell: the look held this long above the object"/>
  <arg name="camera_twist" default="/camera_twist" doc="where arm_bridge_node reads camera twists"/>
  <arg name="grasp_action" default="/grasp" doc="the grasp supervisor's action"/>
  <arg name="orientation" default="/fastorient/orientation" doc="fastorient_node's result on the wrist camera"/>
  <arg name="camera_info" default="/wrist_camera/camera_info" doc="the wrist camera's CameraInfo"/>

  <rosparam command="load" file="$(arg config)" ns="$(arg ns)"/>

  <group ns="$(arg ns)">
    <node pkg="fastorient" type="gaze_node" name="gaze_node" output="screen" respawn="true" respawn_delay="1.0">
      <param name="source" value="$(arg source)"/>
      <param name="pupil_remote" value="$(arg pupil_remote)"/>
      <param name="surface_name" value="$(arg surface_name)"/>
      <rosparam if="$(eval surface_corners not in ('', 'config'))" param="surface_corners" subst_value="true">$(arg surface_corners)</rosparam>
    </node>

    <node pkg="fastorient" type="gaze_teleop_node" name="gaze_teleop_node" output="screen">
      <param name="confirm" value="$(arg confirm)"/>
      <param name="dwell_time" value="$(arg dwell_time)" type="double"/>
      <param name="grasp_action" value="$(arg grasp_action)"/>
      <remap from="camera_twist" to="$(arg camera_twist)"/>
      <remap from="orientation" to="$(arg orientation)"/>
      <remap from="camera_info" to="$(arg camera_info)"/>
    </node>
  </group>
</launch>
