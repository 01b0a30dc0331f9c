"""CAN mock-rig deploy under load (two training runs on both cores): late ticks with the
process at SCHED_OTHER and at SCHED_FIFO (threads created after inherit it); the same seeds."""
import os, sys
from anthro_stack import deploy

def report(name, r):
    late = sum(k for _, k, _ in r.overruns); worst = max((w for *_, w in r.overruns), default=0.0)
    print(f"{name}: success {sum(r.successes)}/{len(r.successes)}, episodes with late ticks {len(r.overruns)}, late ticks {late} of {len(r.successes) * 3000}, worst lateness {worst*1e3:.1f} ms, faults {len(r.faults)}", flush=True)

n, seed, policy = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
r = deploy.run_can("push", policy, n, seed, capture=deploy.Capture(progress=False), channel="f_a")
report("SCHED_OTHER", r)
os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
r = deploy.run_can("push", policy, n, seed, capture=deploy.Capture(progress=False), channel="f_b")
report("SCHED_FIFO 10", r)
