cmake_minimum_required(VERSION 3.10)
project(fastorient)

# Messages, services and the Grasp action; the files in each folder are globbed, so adding
# one needs no edit here.
find_package(catkin REQUIRED COMPONENTS
  message_generation
  dynamic_reconfigure
  std_msgs
  sensor_msgs
  geometry_msgs
  actionlib_msgs
  std_srvs
)

catkin_python_setup()

add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs sensor_msgs geometry_msgs actionlib_msgs std_srvs)

generate_dynamic_reconfigure_options(cfg/FastOrient.cfg)

# The devel space's setup.bash also puts the project's virtual environment first on PATH
# (so rosrun and roslaunch start the Python that has pybullet and the pinned OpenCV).
catkin_add_env_hooks(50.fastorient SHELLS sh DIRECTORY ${PROJECT_SOURCE_DIR}/cmake/env-hooks)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs sensor_msgs geometry_msgs actionlib_msgs std_srvs)

# ---------------------------------------------------------------------------------------------
# The ViSP part: visual servoing with vpServo and image-moment features, exposed to Python as
# the pybind11 module fastorient.control._visp_servo. It is written into the devel space (found
# through fastorient/control/__init__.py's extend_path) and installed into the install space;
# never into src/.
# ---------------------------------------------------------------------------------------------
find_package(VISP REQUIRED COMPONENTS visp_core visp_vs visp_visual_features)
# pybind11 >= 2.13 (Debian 13) defaults to its FindPython mode, whose python_add_library is not
# defined in a catkin package ("Unknown CMake command"); the classic mode works on 2.10 and 2.13.
set(PYBIND11_FINDPYTHON OFF)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_visp_servo src/visp_servo/visp_servo_module.cpp)
target_include_directories(_visp_servo SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
target_link_libraries(_visp_servo PRIVATE ${VISP_LIBRARIES})
target_compile_definitions(_visp_servo PRIVATE ${VISP_DEFINITIONS})
# std::optional in the binding's signatures
target_compile_features(_visp_servo PRIVATE cxx_std_17)
set_target_properties(_visp_servo PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION}/control)

# ---------------------------------------------------------------------------------------------
# Entry points: catkin writes devel-space relays whose shebang is PYTHON_EXECUTABLE (the venv).
# ---------------------------------------------------------------------------------------------
file(GLOB FASTORIENT_NODE_SCRIPTS ${PROJECT_SOURCE_DIR}/scripts/*_node ${PROJECT_SOURCE_DIR}/scripts/*_supervisor
  ${PROJECT_SOURCE_DIR}/scripts/keyboard_teleop)
catkin_install_python(PROGRAMS ${FASTORIENT_NODE_SCRIPTS}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(CODE "set(FASTORIENT_BIN \"${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}\")
set(FASTORIENT_PYTHON \"${PYTHON_EXECUTABLE}\")")
install(SCRIPT cmake/rewrite_shebangs.cmake)

install(TARGETS _visp_servo LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION}/control)
install(DIRECTORY launch_xml config urdf
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  roslaunch_add_file_check(launch_xml USE_TEST_DEPENDENCIES)
  file(GLOB FASTORIENT_ROSTESTS ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  foreach(T ${FASTORIENT_ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()
