"""PyBullet for the simulation modules, imported with its build-time banner sent to stderr.

PyBullet prints its build time to fd 1 when first imported, which would mix into the CLIs'
stdout. The rest of the package (the control library, the ROS nodes on a real arm) imports
:mod:`fastorient.sim.urdf_model` and never PyBullet.
"""
from fastorient.sim.native_output import native_stdout_to_stderr

with native_stdout_to_stderr():
    import pybullet  # noqa: F401
    from pybullet_utils.bullet_client import BulletClient  # noqa: F401

__all__ = ["pybullet", "BulletClient"]
