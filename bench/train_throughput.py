"""Training throughput benchmark entry point; code in ``anthro_stack.bench.train_throughput``."""

from anthro_stack.bench.train_throughput import main

if __name__ == "__main__":
    raise SystemExit(main())
