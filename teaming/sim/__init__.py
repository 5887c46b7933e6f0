"""Everything that touches PyBullet or FCL: the world, the robot, the human body, sensors.

Importing any of it imports pybullet first without the build-time banner that
pybullet's C code prints (``quiet_import``), so no command's output carries it.
"""

from teaming.sim.quiet_import import import_pybullet_quietly

import_pybullet_quietly()
