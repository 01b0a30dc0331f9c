"""Command-layer benchmark entry point; the code lives in ``anthro_stack.bench.command_layer``."""

from anthro_stack.bench.command_layer import main

if __name__ == "__main__":
    raise SystemExit(main())
