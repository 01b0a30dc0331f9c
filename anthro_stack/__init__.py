"""anthro_stack: a sim-to-real control stack for a 7-DOF anthropomorphic arm with a hand.

Importing the package registers the Gymnasium ids (``AnthroPush-v0``,
``AnthroPickAndPlace-v0``) by string entry points, as ``import panda_gym`` does, and imports no
simulator, kinematics library, torch or CAN driver; the subpackages do (see README.md and
``../shared/ARCHITECTURE.md`` for the layout).
"""

from anthro_stack.envs import ENV_IDS

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "__version__"]
