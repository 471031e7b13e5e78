"""The simulation's physics rate: the one home of this number."""

#: PyBullet steps per simulated second.
PHYSICS_RATE = 240.0
#: Seconds per physics step.
TIME_STEP = 1.0 / PHYSICS_RATE
