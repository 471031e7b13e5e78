<?xml version="1.0"?>
<package format="3">
  <name>fastorient</name>
  <version>0.1.0</version>
  <description>
    FastOrient: lightweight computer vision for wrist control in assistive robotic grasping.
    An eye-in-hand camera finds the object the user reaches for, measures its long axis and
    turns the wrist so that the gripper closes across it; ViSP visual servoing does the final
    approach. Includes a PyBullet UR10 simulation of the paper's V-REP setup.
  </description>
  <maintainer email="fastorient@example.org">FastOrient developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_depend>visp</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <build_depend>python3-dev</build_depend>

  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>actionlib_msgs</depend>
  <depend>std_srvs</depend>
  <depend>dynamic_reconfigure</depend>
  <!-- the gripper's GripperCommand action (vendor/control_msgs when the system has none) -->
  <depend>control_msgs</depend>

  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>python3-evdev</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-skimage</test_depend>

  <export>
  </export>
</package>
