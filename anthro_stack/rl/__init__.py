"""DDPG + HER + expert data + action clip scaling (torch and numpy only).

This package never imports ``envs``, ``control`` or ``targets``: it receives the env through the
Gymnasium API and the reward as a pure ``compute_reward`` function.
"""
