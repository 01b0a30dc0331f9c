"""The live view's handle on the control side: a viewer process and a bounded queue to it.

:meth:`LiveView.publish` is the only call the run makes per policy step: a non-blocking put of
one :class:`~anthro_stack.view.recording.ViewStep`, packed into one float array and a few
scalars without its ticks (:func:`~anthro_stack.view.recording.pack`; the queue's feeder thread
pickles it). When
the viewer falls behind (a slow browser, a slow machine) the queue fills and the step is
dropped and counted, so the control loop never waits for the view. The viewer runs in a
separate process (:func:`~anthro_stack.view.server.serve_live`): its drawing and its web server
do not share this process's interpreter lock with the control loop.
"""

from __future__ import annotations

import multiprocessing as mp
import queue as queue_mod
import time
from typing import Any

from anthro_stack.view.recording import ViewStep, pack
from anthro_stack.view.server import SceneSpec, serve_live

#: steps the queue holds before new ones are dropped (~2.5 s at 12 Hz)
QUEUE_STEPS = 32
#: the longest wait for the viewer process to serve its page [s] (it imports and builds the
#: scene's meshes and clearance model first)
START_TIMEOUT = 120.0


class Channel:
    """What the two processes share: the step queue, the served port, and the stop flag."""

    def __init__(self, ctx: Any) -> None:
        self.queue = ctx.Queue(maxsize=QUEUE_STEPS)
        self._port = ctx.Value("i", 0)
        self._ready = ctx.Event()
        self._stop = ctx.Event()

    def ready(self, port: int) -> None:
        self._port.value = port
        self._ready.set()

    def wait_ready(self, process: Any, timeout: float) -> int:
        """The served port, once ``process`` serves it; raises if it exits or takes longer
        than ``timeout`` [s]."""
        deadline = time.monotonic() + timeout
        while not self._ready.wait(0.1):
            if not process.is_alive():
                raise RuntimeError(
                    f"the 3D view's process exited with code {process.exitcode} (its error is "
                    "printed above)"
                )
            if time.monotonic() > deadline:
                raise RuntimeError(f"the 3D view did not start within {timeout:.0f} s")
        return int(self._port.value)

    def stop(self) -> None:
        self._stop.set()

    def stopped(self) -> bool:
        return self._stop.is_set()


class LiveView:
    """Serve the live view of ``spec`` on ``port`` (0: any free port) from a viewer process;
    :attr:`url` is its address once the constructor returns."""

    def __init__(self, spec: SceneSpec, port: int = 8080) -> None:
        ctx = mp.get_context("spawn")  # a fresh interpreter: no forked PyBullet or Ray state
        self.channel = Channel(ctx)
        self.process = ctx.Process(
            target=serve_live, args=(spec, port, self.channel), name="anthro-view", daemon=True
        )
        self.process.start()
        try:
            self.port = self.channel.wait_ready(self.process, START_TIMEOUT)
        except RuntimeError:
            self.process.kill()
            raise
        self.url = f"http://127.0.0.1:{self.port}"
        self.sent = self.dropped = 0
        # the queue's feeder thread starts with the first put: now, at this thread's priority,
        # not inside a run's real-time section (whose threads inherit its SCHED_FIFO)
        self.channel.queue.put(None)

    def publish(self, step: ViewStep) -> None:
        """Hand ``step`` to the viewer, or drop it if the viewer is behind (never blocks)."""
        try:
            self.channel.queue.put_nowait(pack(step))
            self.sent += 1
        except queue_mod.Full:
            self.dropped += 1

    def close(self) -> None:
        """Stop the viewer process (the page goes away)."""
        self.channel.stop()
        self.process.join(timeout=10)
        if self.process.is_alive():
            self.process.kill()
        self.channel.queue.cancel_join_thread()
