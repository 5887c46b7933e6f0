"""Everything that touches PyBullet or FCL: the world, the robot, the human body, sensors."""
