"""The grasp supervisor: a ROS-free state machine from the object in view to a lifted grasp.

- :mod:`.types`: stages, :class:`Observation`, :class:`Command`, :class:`GraspResult`;
- :mod:`.config`: :class:`SupervisorConfig`;
- :mod:`.machine`: :class:`GraspSupervisor` (the core and SERVO), with the stages in
  :mod:`.look` (ORIENT) and :mod:`.grasp` (GRASP, LIFT, VERIFY).

Example (lock-step)::

    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(t=0.0)
    while not sup.done:
        cmd = sup.update(observation_from_the_robot())
        actuation = executor.step(cmd, t, camera_position, camera_rotation, wrist, gripper)
    print(sup.result)
"""
from fastorient.control.supervisor.config import SupervisorConfig
from fastorient.control.supervisor.machine import GraspSupervisor, library_wrist_rule
from fastorient.control.supervisor.types import (CARTESIAN_KINDS, MOTION_KINDS, TERMINAL, WORK_STAGES, Command,
                                                 CommandKind, GraspResult, GripperState, Observation, Stage)

__all__ = ["SupervisorConfig", "GraspSupervisor", "library_wrist_rule", "CARTESIAN_KINDS", "MOTION_KINDS",
           "TERMINAL", "WORK_STAGES", "Command", "CommandKind", "GraspResult", "GripperState", "Observation",
           "Stage"]
