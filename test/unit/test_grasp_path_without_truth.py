"""The grasp path reads only what a real arm offers: no simulator service, no PyBullet.

Decisions in the grasp (the supervisor, the motion executor, the arm bridge, the servo and their
ROS nodes) must never read the simulator's ground truth; the nodes under ros/ never import
PyBullet. A static check over the source, so it fails the moment someone reaches for the truth.
"""
import ast
import pathlib

import numpy as np

SRC = pathlib.Path(__file__).resolve().parents[2] / "src" / "fastorient"
GRASP_PATH = [*sorted((SRC / "control").rglob("*.py")),
              SRC / "ros" / "grasp_supervisor_node.py", SRC / "ros" / "grasp_inputs.py",
              SRC / "ros" / "camera_info_conversion.py",
              SRC / "ros" / "arm_bridge_node.py",
              SRC / "ros" / "servo_node.py", SRC / "ros" / "teleop_node.py"]
SIM_ONLY = ("GetGroundTruth", "get_ground_truth", "ResetScene", "reset_scene", "SimMotion", "hide_object",
            "StepSim", "ground_truth", "is_held")


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_the_grasp_path_names_no_simulator_service_or_truth():
    bad = [(p.name, word) for p in GRASP_PATH for word in SIM_ONLY if word in p.read_text()]
    assert bad == []


def test_the_grasp_path_imports_nothing_of_the_simulation_but_the_robot_model():
    bad = [(p.name, m) for p in GRASP_PATH for m in _imports(p)
           if m.startswith(("fastorient.sim", "fastorient.eval", "pybullet")) and m != "fastorient.sim.urdf_model"
           and not (m == "fastorient.sim" and "urdf_model" in p.read_text())]
    assert bad == []


def test_no_ros_node_imports_pybullet():
    bad = [p.name for p in sorted((SRC / "ros").glob("*.py")) if any(m.startswith("pybullet") for m in _imports(p))]
    assert bad == []


def test_the_control_library_loads_without_pybullet():
    import subprocess
    import sys
    code = ("import sys; import fastorient.control.supervisor, fastorient.control.motion_executor, "
            "fastorient.control.arm_bridge, fastorient.control.servo_stage; "
            "sys.exit(1 if 'pybullet' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
