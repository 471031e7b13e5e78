<!-- fastorient_node alone, in namespace <ns>, reading <image> (relative to <ns>).
     Publishes <ns>/orientation, <ns>/debug_image; service <ns>/estimate.
     roslaunch fastorient fastorient.launch image:=/camera/image_raw -->
<launch>
  <arg name="ns" default="fastorient" doc="namespace of the node's topics and service"/>
  <arg name="image" default="/camera/image_raw" doc="the image topic to read (remapped onto image_raw)"/>
  <arg name="config" default="$(find fastorient)/config/fastorient.yaml" doc="private parameters (YAML)"/>
  <arg name="mode" default="improved" doc="improved or paper"/>
  <arg name="max_age" default="0.5" doc="[s] older frames are dropped"/>
  <arg name="image_transport" default="raw" doc="raw: read image; compressed: read image/compressed (JPEG or PNG)"/>
  <arg name="respawn" default="true" doc="restart fastorient_node if it dies (it holds no state: an estimate request in progress fails, the next one works)"/>
  <arg name="respawn_delay" default="1.0" doc="[s] wait before restarting it"/>

  <group ns="$(arg ns)">
    <node pkg="fastorient" type="fastorient_node" name="fastorient_node" output="screen"
          respawn="$(arg respawn)" respawn_delay="$(arg respawn_delay)">
      <rosparam command="load" file="$(arg config)"/>
      <param name="mode" value="$(arg mode)"/>
      <param name="max_age" value="$(arg max_age)" type="double"/>
      <param name="image_transport" value="$(arg image_transport)"/>
      <remap from="image_raw" to="$(arg image)"/>
    </node>
  </group>
</launch>
