"""IK benchmark entry point; the code lives in ``anthro_stack.bench.ik``."""

from anthro_stack.bench.ik import main

if __name__ == "__main__":
    raise SystemExit(main())
