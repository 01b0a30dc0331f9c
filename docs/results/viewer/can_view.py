"""CAN mock-rig deploy: late ticks (TickClock) without the live view, with it and no page open,
and with a headless chromium (its own process) drawing the page; the same seeds."""
import subprocess, sys, time
from anthro_stack import deploy
from anthro_stack.view.live import LiveView
from anthro_stack.view.server import scene_spec

def report(name, r):
    late = sum(k for _, k, _ in r.overruns); worst = max((w for *_, w in r.overruns), default=0.0)
    print(f"{name}: success {sum(r.successes)}/{len(r.successes)}, episodes with late ticks {len(r.overruns)}, late ticks {late} of {len(r.successes) * 3000}, worst lateness {worst*1e3:.1f} ms, faults {len(r.faults)}", flush=True)

def main():
    n, seed, policy = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    r = deploy.run_can("push", policy, n, seed, capture=deploy.Capture(progress=False), channel="m_a")
    report("without --view", r)
    live = LiveView(scene_spec("push", "can measure", "anthro_arm"), port=0)
    r = deploy.run_can("push", policy, n, seed, capture=deploy.Capture(progress=False, sinks=(live,)), channel="m_b")
    report(f"with --view, no page open ({live.sent} sent, {live.dropped} dropped)", r)
    for name, pin in (("on any core", []), ("pinned to the viewer's core (taskset -c 1)", ["taskset", "-c", "1"])):
        browser = subprocess.Popen(pin + [sys.executable, __file__.replace("can_view.py", "browser.py"), live.url, str(13 * n + 5)], stdout=subprocess.PIPE, text=True)
        print(browser.stdout.readline().strip(), flush=True)
        sent = live.sent
        r = deploy.run_can("push", policy, n, seed, capture=deploy.Capture(progress=False, sinks=(live,)), channel="m_c" + str(len(pin)))
        report(f"with --view and a headless chromium (software GL, its own process) {name} ({live.sent - sent} sent, {live.dropped} dropped)", r)
        browser.wait()
    live.close()

if __name__ == "__main__":
    main()
