"""Runtime latency benchmark entry point; code in ``anthro_stack.bench.runtime_latency``."""

from anthro_stack.bench.runtime_latency import main

if __name__ == "__main__":
    raise SystemExit(main())
