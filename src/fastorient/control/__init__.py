"""fastorient.control.

The ViSP binding ``_visp_servo`` is a compiled module that catkin builds into the devel space
(``devel/lib/python3/dist-packages/fastorient/control/``) and installs into the install space,
never into the source tree: ``extend_path`` adds every ``fastorient/control`` directory on
``sys.path`` (the devel space's among them) to this package's path.
"""
from pkgutil import extend_path

__path__ = extend_path(__path__, __name__)
