"""Hardware-in-the-loop rig: mock MIT motors on a python-can bus, fault scenarios."""
