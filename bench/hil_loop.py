"""HIL loop benchmark entry point; code in ``anthro_stack.bench.hil_loop``."""

from anthro_stack.bench.hil_loop import main

if __name__ == "__main__":
    raise SystemExit(main())
