"""Env throughput benchmark entry point; code in ``anthro_stack.bench.env_throughput``."""

from anthro_stack.bench.env_throughput import main

if __name__ == "__main__":
    raise SystemExit(main())
