"""anthro_stack: a sim-to-real control stack for a 7-DOF anthropomorphic arm with a hand.

Importing the package imports no simulator, kinematics library, torch or CAN driver; the
subpackages do (see README.md and ../shared/ARCHITECTURE.md for the layout).
"""

__version__ = "0.1.0"
