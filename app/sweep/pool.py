"""Where a sweep's independent jobs run: here, one after another, or on Ray's workers.

A job is a function and its arguments; the function must be importable on the workers (a module of
bwibots, or a benchmark's). A job that raises, or whose worker dies under it (killed, out of
memory, its node lost), is run once more; if that fails too, its outcome carries the error and the
other jobs go on. Outcomes come back as jobs finish, not in the order given.

A local Ray is started for the pool unless `address` names a running cluster: `HOST:PORT` of its
head (on one of the cluster's nodes), `ray://HOST:PORT` (Ray Client, from anywhere) or `auto`. The
local Ray listens on 127.0.0.2, as app/sweep/head.py's does (it says why), and keeps its files in a
folder of its own, removed when the pool closes: its session (not the /tmp/ray every user shares)
and its authentication token (Ray 2.61 and later would make one and keep it in ~/.ray/auth_token).
It takes 7-9 s to come up on a 2-core machine; running jobs in this process meanwhile was tried and slowed its start
twofold (bench/sweep.py: Ray up after 16 s instead of 8, no gain).
"""

from __future__ import annotations

import os
import secrets
import shutil
import socket
import tempfile
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from app.sweep.head import LOCAL_NODE_IP, MODE, TOKEN
from app.sweep.probe import CONNECT_TIMEOUT, Unanswered, check_address
from world.stop import StopRequest
from world.storage import write_atomically

ATTEMPTS = 2  # a job that crashes is tried once more
TOKEN_PATH = "RAY_AUTH_TOKEN_PATH"  # the file Ray reads its token from, when RAY_AUTH_TOKEN is not set
# One token for every local Ray of this process: Ray's driver keeps the first token it read for good.
PROCESS_TOKEN = secrets.token_hex(32)


class PoolError(Exception):
    """Ray could not be started, or the cluster does not answer."""


@dataclass(frozen=True)
class Job:
    key: str
    args: tuple


@dataclass
class Outcome:
    """How one job ended: its value, or the error of its last attempt."""

    key: str
    value: Any = None
    error: str = ""
    attempts: int = 1
    seconds: float = 0.0  # the job's own time, measured where it ran
    worker: str = ""  # host:pid of the process that ran it

    @property
    def ok(self) -> bool:
        return not self.error


def timed_call(fn: Callable[..., Any], args: tuple) -> tuple[Any, float, str]:
    """Call fn(*args) where the job runs; return its value, its seconds and who ran it."""
    started = time.perf_counter()
    value = fn(*args)
    return value, time.perf_counter() - started, f"{socket.gethostname()}:{os.getpid()}"


def describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


class SerialPool:
    """Every job in this process, one after another: the baseline, and a sweep with no Ray."""

    slots = 1

    def run(self, fn: Callable[..., Any], jobs: Iterable[Job], stop: StopRequest | None = None) -> Iterator[Outcome]:
        for job in jobs:
            if stop is not None and stop.requested:
                return
            error = ""
            for attempt in range(1, ATTEMPTS + 1):
                try:
                    value, seconds, worker = timed_call(fn, job.args)
                except Exception as exc:  # the job's own failure: recorded, and the others go on
                    error = describe(exc)
                    continue
                yield Outcome(job.key, value, "", attempt, seconds, worker)
                break
            else:
                yield Outcome(job.key, None, error, ATTEMPTS)

    def close(self) -> None:
        pass


class RayPool:
    """Jobs on Ray workers, at most `slots` at a time (the local Ray's CPUs, or the cluster's)."""

    def __init__(self, workers: int | None = None, address: str | None = None,
                 runtime_env: dict[str, Any] | None = None):
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no reports home from a lab's machines
        if workers is not None and workers < 1:
            raise PoolError("--workers: 1 or more")
        if address:
            reachable(address)  # before importing Ray: that alone takes seconds
        import ray

        self.ray = ray
        self.folder: Path | None = None  # a local Ray's own
        self._token_path_before: str | None = None
        started = time.perf_counter()  # Ray's start, as bench/sweep.py reports it: not its import
        try:
            if address:
                ray.init(address=address, runtime_env=runtime_env, log_to_driver=False, logging_level="WARNING")
            else:
                self._own_folder()
                ray.init(address="local", num_cpus=workers or os.cpu_count() or 1, include_dashboard=False,  # our own
                         log_to_driver=False, logging_level="WARNING", _node_ip_address=LOCAL_NODE_IP,
                         runtime_env=runtime_env, _temp_dir=str(self.folder))
        except (ConnectionError, RuntimeError, ValueError) as exc:
            self._let_go_of_folder()
            raise PoolError(f"Ray could not start{f' at {address}' if address else ''}: {exc}") from exc
        self.start_seconds = time.perf_counter() - started
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.slots = max(1, min(workers, cpus) if workers else cpus)
        self._task = ray.remote(num_cpus=1, max_retries=0)(timed_call)
        self._pending: dict[Any, tuple[Job, int]] = {}

    def run(self, fn: Callable[..., Any], jobs: Iterable[Job], stop: StopRequest | None = None) -> Iterator[Outcome]:
        """Each job's outcome as it finishes. With `stop`, return (leaving the rest pending, for `close`)
        within a fraction of a second of its request: a flag polled between waits, because a
        KeyboardInterrupt raised inside Ray's compiled wait does not always come out as one."""
        queue = deque(jobs)
        fn_ref = self.ray.put(fn)  # shipped once, not with every job

        def submit(job: Job, attempt: int) -> None:
            self._pending[self._task.remote(fn_ref, job.args)] = (job, attempt)

        while queue or self._pending:
            while queue and len(self._pending) < self.slots:
                submit(queue.popleft(), 1)
            if stop is not None and stop.requested:
                return
            ready, _ = self.ray.wait(list(self._pending), num_returns=1, timeout=None if stop is None else 0.2)
            for ref in ready:
                job, attempt = self._pending.pop(ref)
                try:
                    value, seconds, worker = self.ray.get(ref)
                except self.ray.exceptions.RayError as exc:
                    if attempt < ATTEMPTS:
                        submit(job, attempt + 1)
                    else:
                        yield Outcome(job.key, None, _ray_error(exc), attempt)
                    continue
                yield Outcome(job.key, value, "", attempt, seconds, worker)

    def close(self) -> None:
        """Cancel what is still running (an interrupted sweep) and let go of Ray."""
        for ref in self._pending:
            try:
                self.ray.cancel(ref, force=True)
            except Exception:  # already finished, or its worker already gone: nothing left to stop
                pass
        self._pending.clear()
        self.ray.shutdown()
        self._let_go_of_folder()

    def _own_folder(self) -> None:
        """The local Ray's folder, and its token there (unless RAY_AUTH_TOKEN gives one, or the user
        turned token authentication off), named by RAY_AUTH_TOKEN_PATH for it and its workers."""
        self.folder = Path(tempfile.mkdtemp(prefix="ray-", dir="/tmp"))  # short: Ray's socket paths have a limit
        if os.environ.get(TOKEN) or os.environ.get(MODE) == "disabled":
            return
        token = self.folder / "auth_token"
        write_atomically(token, PROCESS_TOKEN)  # readable by this user only (mkstemp)
        self._token_path_before = os.environ.get(TOKEN_PATH, "")
        os.environ[TOKEN_PATH] = str(token)

    def _let_go_of_folder(self) -> None:
        if self.folder is None:
            return
        if self._token_path_before is not None:
            if self._token_path_before:
                os.environ[TOKEN_PATH] = self._token_path_before
            else:
                os.environ.pop(TOKEN_PATH, None)
            self._token_path_before = None
        shutil.rmtree(self.folder, ignore_errors=True)
        self.folder = None


def map_jobs(fn: Callable[..., Any], arguments: list[tuple], workers: int | None = None,
             address: str | None = None) -> list[Any]:
    """fn(*a) for each a, in order: in this process when neither `workers` nor `address` is given,
    else on Ray. For the benchmarks' independent parts; any job that fails twice raises PoolError."""
    pool: SerialPool | RayPool = SerialPool() if workers is None and address is None \
        else RayPool(workers, address)
    try:
        jobs = [Job(str(i), a) for i, a in enumerate(arguments)]
        done = {o.key: o for o in pool.run(fn, jobs)}
    finally:
        pool.close()
    failed = [o for o in done.values() if not o.ok]
    if failed:
        raise PoolError(f"{len(failed)} of {len(jobs)} jobs failed; the first: {failed[0].error}")
    return [done[j.key].value for j in jobs]


def shipped(base: Path, leave_out: list[str]) -> dict[str, Any]:
    """The runtime_env that copies the folder a sweep was started from to a cluster's workers."""
    return {"working_dir": str(base), "excludes": [".git", "__pycache__", "*.mcap", *leave_out]}


def reachable(address: str) -> None:
    """Raise PoolError unless a Ray head answers at `address` within CONNECT_TIMEOUT seconds in all
    (app/sweep/probe.py; ray.init would wait minutes)."""
    try:
        check_address(address, CONNECT_TIMEOUT)
    except Unanswered as exc:
        raise PoolError(str(exc)) from None


def _ray_error(exc: BaseException) -> str:
    cause = getattr(exc, "cause", None)  # RayTaskError: the job's own exception
    if isinstance(cause, BaseException):
        return describe(cause)
    first = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {first[0] if first else ''}"
