"""Running many independent jobs: in this process, on a local process pool, or on Ray.

Every command that runs many rollouts (collect, evaluate, demos, train-behavior) hands its
jobs to a Runner, so each takes the same flags (--backend, --workers, --address) and each can
move from one machine to a Ray cluster. Results come back in completion order; the callers
commit each one as it arrives, so a run that ends early (a dead worker, Ctrl-C) keeps what
finished and the same command resumes it.
"""
from __future__ import annotations

import os
import signal
import socket
from dataclasses import dataclass

from vglb.errors import VglbError

BACKENDS = ("local", "ray")
RAY_CONNECT_TIMEOUT = 10.0  # s to wait for a Ray cluster's address to answer
RESUME = "the finished jobs are kept: run the same command again to resume"
PR_SET_PDEATHSIG = 1  # linux/prctl.h


def available_cpus() -> int:
    return len(os.sched_getaffinity(0))


@dataclass(frozen=True)
class Runner:
    """Where jobs run. `workers`: processes (local) or CPUs (local Ray); default all cores.
    `address`: an existing Ray cluster (backend "ray" only)."""

    backend: str = "local"
    workers: int | None = None
    address: str | None = None

    def __post_init__(self):
        if self.backend not in BACKENDS:
            raise VglbError(f"unknown backend {self.backend!r}; choose one of: {', '.join(BACKENDS)}")
        if self.workers is not None and (isinstance(self.workers, bool) or not isinstance(self.workers, int)
                                         or self.workers < 1):
            raise VglbError(f"--workers must be a whole number of at least 1, got {self.workers!r}")
        if self.address is not None and self.backend != "ray":
            raise VglbError("--address names a Ray cluster: use it with --backend ray")
        if self.address is not None and self.workers is not None:
            raise VglbError("--workers sizes a process pool or a local Ray; a Ray cluster (--address) has its own")

    def map(self, fn, jobs: list):
        """Yield fn(job) for every job, in completion order. `fn` must be a module-level
        function (workers import it)."""
        jobs = list(jobs)
        if not jobs:
            return
        if self.backend == "ray":
            yield from _run_ray(fn, jobs, self.workers, self.address)
            return
        workers = min(self.workers or available_cpus(), len(jobs))
        if workers == 1:
            for job in jobs:
                yield fn(job)
            return
        yield from _run_pool(fn, jobs, workers)


def _run_pool(fn, jobs: list, workers: int):
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    # spawn, not fork: each worker gets a fresh GL and MuJoCo state.
    pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_worker_init)
    finished, procs = False, []
    try:
        pending = {pool.submit(fn, job) for job in jobs}
        procs = list(getattr(pool, "_processes", {}).values())  # kept: a broken pool forgets its workers
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                try:
                    yield future.result()
                except BrokenProcessPool as err:
                    for p in procs:
                        p.join(timeout=5)
                    codes = [p.exitcode for p in procs if p.exitcode]
                    codes = [c for c in codes if c != -signal.SIGTERM] or codes  # the pool stops the others so
                    how = ", ".join(_exit_text(c) for c in codes) or "it exited"
                    raise VglbError(f"a worker process died while running a job ({how}); {RESUME}") from err
        finished = True
    finally:
        if not finished:  # an error or Ctrl-C: stop the workers now rather than after their jobs
            for p in procs:
                p.terminate()
        pool.shutdown(wait=finished, cancel_futures=True)


def _exit_text(code: int) -> str:
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _worker_init() -> None:
    os.environ["OMP_NUM_THREADS"] = "1"  # one core per worker process (read when torch loads)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the main process's to handle
    _die_with_parent()
    import vglb  # noqa: F401  (GL backend chosen before MuJoCo loads)


def _die_with_parent() -> None:
    """A worker whose main process dies (a kill, kill -9 included: no finally runs there) is
    sent SIGTERM by the kernel instead of running on, orphaned, through its jobs. Linux only
    (elsewhere the pool's own shutdown is all there is)."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        return
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


def _check_address(address: str) -> None:
    """A clear error, fast, when nothing answers at a Ray address (ray.init would retry for minutes)."""
    if address == "auto":
        return
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        raise VglbError(f"--address must be HOST:PORT of a Ray cluster's head, got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=RAY_CONNECT_TIMEOUT).close()
    except OSError as err:
        raise VglbError(f"no Ray cluster answers at {address} ({err}); start one with 'ray start --head' "
                        "or leave out --address for a local one") from err


def _run_ray(fn, jobs: list, workers: int | None, address: str | None):
    try:
        import ray
    except ImportError as err:
        raise VglbError("the Ray backend needs ray: pip install 'ray==2.60.0'") from err
    started = not ray.is_initialized()
    if started:
        if address:  # a cluster the user trusts: its workers run vglb code on the pickled jobs
            _check_address(address)
            kwargs = {"address": address}
        else:
            # A local Ray serves no dashboard (below). Its other servers listen on every interface:
            # Ray 2.60 cannot bind them to 127.0.0.1 (with _node_ip_address="127.0.0.1" its GCS and
            # raylet still listen on *, checked with `ss -ltnp`), and its token authentication cannot
            # be switched on from here (its config is read when ray is imported). README says so.
            kwargs = {"num_cpus": workers or available_cpus()}
        ray.init(include_dashboard=False, logging_level="ERROR", log_to_driver=False, **kwargs)
    try:
        task = ray.remote(num_cpus=1)(fn)
        pending = [task.remote(j) for j in jobs]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            try:
                yield ray.get(ready[0])
            except ray.exceptions.RayTaskError as err:
                if isinstance(err.cause, VglbError):
                    raise err.cause from None
                raise
            except ray.exceptions.RayError as err:  # a worker or node died
                raise VglbError(f"a Ray worker failed while running a job ({type(err).__name__}); {RESUME}") from err
    finally:
        if started:
            ray.shutdown()


DEVICES = ("auto", "cpu", "cuda")


def torch_device(name: str = "auto"):
    """Where training runs: "auto" is a CUDA GPU when there is one, else the CPU."""
    import torch

    if name not in DEVICES:
        raise VglbError(f"unknown device {name!r}; choose one of: {', '.join(DEVICES)}")
    if name == "cuda" and not torch.cuda.is_available():
        raise VglbError("--device cuda: no CUDA GPU is available here (use --device cpu or auto)")
    return torch.device("cuda" if name == "cuda" or (name == "auto" and torch.cuda.is_available()) else "cpu")
