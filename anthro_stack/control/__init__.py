"""Kinematics and trajectory generation: the only importers of pinocchio, placo and ruckig."""
