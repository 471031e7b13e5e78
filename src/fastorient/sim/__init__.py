"""fastorient.sim: the PyBullet UR10 simulation of the paper's V-REP set-up (see world.py).

Importing the package does not import PyBullet (:mod:`fastorient.sim.bullet` does, for the
modules that need it), so :mod:`fastorient.sim.urdf_model` -- the robot's numbers -- is light.
"""
