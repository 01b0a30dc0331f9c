"""Tasks: goal sampling, success and the vectorized sparse reward (paper eq. 10)."""
