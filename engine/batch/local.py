"""The local backend: up to N jobs at once, each in a fresh forked process (so no job can
see another's module state, and a crash or a hang ends only its own process)."""

from __future__ import annotations

import multiprocessing as mp
import signal
import time
from collections.abc import Callable
from multiprocessing.connection import wait

from engine.batch.jobs import Job
from engine.batch.worker import discard_partial_dump, result_line, run_job


def _child(job: Job, dumps: str | None, conn) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what Ctrl-C stops
    conn.send(run_job(job, dumps))
    conn.close()


def _death(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"worker died ({signal.Signals(-code).name})"
        except ValueError:
            return f"worker died (signal {-code})"
    return f"worker died (exit code {code}) before it reported"


def run_local(jobs: list[Job], workers: int, timeout: float | None, dumps: str | None,
              done: Callable[[Job, dict], None]) -> None:
    """Run every job, calling `done(job, result)` as each finishes (in any order)."""
    import engine.run.app  # noqa: F401  (imported once here, so every fork starts warm)

    ctx = mp.get_context("fork")
    pending = list(jobs)
    running: dict = {}   # receiving end -> (job, process, deadline)
    finish = done

    try:
        while pending or running:
            while pending and len(running) < workers:
                job = pending.pop(0)
                recv, send = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_child, args=(job, dumps, send), daemon=True)
                proc.start()
                send.close()
                running[recv] = (job, proc, None if timeout is None else time.monotonic() + timeout)
            deadlines = [d for _, _, d in running.values() if d is not None]
            wait_s = None if not deadlines else max(0.0, min(deadlines) - time.monotonic())
            for recv in wait(list(running), timeout=wait_s):
                job, proc, _ = running.pop(recv)
                try:
                    result = recv.recv()
                except EOFError:
                    proc.join()
                    result = result_line(job, False, _death(proc.exitcode), 0, 0.0, None, None)
                proc.join()
                recv.close()
                finish(job, result)
            now = time.monotonic()
            for recv, (job, proc, deadline) in list(running.items()):
                if deadline is not None and now >= deadline:
                    proc.kill()
                    proc.join()
                    recv.close()
                    discard_partial_dump(dumps, job)
                    del running[recv]
                    finish(job, result_line(job, False, f"timed out after {timeout:g} s", 0, timeout,
                                            None, None))
    finally:
        for recv, (job, proc, _) in running.items():  # interrupted: nothing is left running
            proc.kill()
            proc.join()
            recv.close()
            discard_partial_dump(dumps, job)
