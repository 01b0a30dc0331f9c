"""CAN-bus target: MIT/Damiao motor protocol (pure encode/decode) and the python-can target."""
