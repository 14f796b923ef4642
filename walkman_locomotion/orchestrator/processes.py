"""Start nodes as OS processes, tee their output to log files, and always stop them.

Each node runs in its own session / process group; stopping escalates SIGINT -> SIGTERM -> SIGKILL
on the whole group (a spinning rclpy process may ignore SIGTERM). Children also
get a parent-death signal (Linux prctl), so even a SIGKILLed orchestrator leaves no process behind
(a killed node's Fast DDS shared-memory files stay: `walkman shm-clean`, `shm_cleanup`).
`ProcessGroup` is a context manager and registers an atexit sweep: every exit path stops every node.
"""

from __future__ import annotations

import atexit
import collections
import ctypes
import fcntl
import logging
import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

log = logging.getLogger(__name__)

_PR_SET_PDEATHSIG = 1
_prctl: Callable[..., int] | None
try:
    _prctl = ctypes.CDLL(None, use_errno=True).prctl
except (OSError, AttributeError):  # not Linux
    _prctl = None

LineCallback = Callable[[str, str], None]


def set_parent_death_signal(sig: int = signal.SIGKILL) -> None:
    """In a child (preexec_fn): have the kernel send `sig` when the parent dies (Linux prctl)."""
    if _prctl is not None:
        _prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0)


@dataclass(frozen=True)
class NodeSpec:
    """How to run one node.

    Attributes:
        name: node name (also the log file stem and the output prefix).
        argv: command line.
        ready_line: substring of an output line the node prints when ready; `start` waits for it.
        death_signal: signal the child gets if the orchestrator dies (SIGKILL; SIGTERM for the
            recorder, so it can finalize its file).
        sigint_timeout: [s] waited after SIGINT before SIGTERM.
        sigterm_timeout: [s] waited after SIGTERM before SIGKILL.
        niceness: added to the child's nice value (the recorder runs below the control loop,
            which in lockstep is never busy on both cores at once).
    """

    name: str
    argv: list[str]
    ready_line: str | None = None
    death_signal: int = signal.SIGKILL
    sigint_timeout: float = 5.0
    sigterm_timeout: float = 3.0
    niceness: int = 0


def _exit_status(pid: int) -> int | None:
    """Exit code of child `pid` (negative: killed by that signal), not reaped; None if running."""
    try:
        info = os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
    except ChildProcessError:
        return None
    if info is None or info.si_pid == 0:
        return None
    return info.si_status if info.si_code == os.CLD_EXITED else -info.si_status


class NodeProcess:
    """A running node: its Popen, its log file and the tail of its output."""

    def __init__(
        self, spec: NodeSpec, log_path: Path, env: dict[str, str], on_line: LineCallback
    ) -> None:
        """Build it (see the class docstring)."""
        log_path.parent.mkdir(parents=True, exist_ok=True)
        logfile = open(log_path, "w", buffering=1)  # noqa: SIM115 - closed by the reader thread
        death = spec.death_signal
        niceness = spec.niceness

        def preexec() -> None:
            set_parent_death_signal(death)
            if niceness:
                os.nice(niceness)

        proc = subprocess.Popen(
            spec.argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
            preexec_fn=preexec,
        )
        self.spec = spec
        self.log_path = log_path
        self.proc = proc
        self.pid = proc.pid
        self.started = time.monotonic()
        self.ended: float | None = None
        self._tail: collections.deque[str] = collections.deque(maxlen=40)
        self._lines_seen = threading.Condition()
        self._reader = threading.Thread(
            target=self._read,
            args=(proc.stdout, logfile, on_line),
            name=f"log-{spec.name}",
            daemon=True,
        )
        self._reader.start()

    def _read(self, stream: IO[bytes], logfile: IO[str], on_line: LineCallback) -> None:
        with logfile:
            for raw in iter(stream.readline, b""):
                line = raw.decode(errors="replace").rstrip("\n")
                logfile.write(line + "\n")
                with self._lines_seen:
                    self._tail.append(line)
                    self._lines_seen.notify_all()
                on_line(self.spec.name, line)
        stream.close()

    def exit_code(self) -> int | None:
        """Exit code (negative: killed by that signal), None while running. Does not reap."""
        if self.proc.returncode is not None:
            return self.proc.returncode
        code = _exit_status(self.pid)
        if code is not None and self.ended is None:
            self.ended = time.monotonic()
        return code

    def wait_ready(self, timeout: float) -> bool:
        """Wait for a line containing `spec.ready_line` (True), or exit / timeout (False)."""
        if self.spec.ready_line is None:
            return True
        deadline = time.monotonic() + timeout
        with self._lines_seen:
            while not any(self.spec.ready_line in ln for ln in self._tail):
                if self.exit_code() is not None or time.monotonic() > deadline:
                    return False
                self._lines_seen.wait(0.05)
        return True

    def tail(self, n: int = 20) -> str:
        """The last `n` output lines."""
        with self._lines_seen:
            return "\n".join(list(self._tail)[-n:])

    def _signal_group(self, sig: int) -> None:
        try:
            os.killpg(
                self.pid, sig
            )  # pgid == pid (own session); the zombie leader keeps it reserved
        except (ProcessLookupError, PermissionError):
            pass

    def _wait(self, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while self.exit_code() is None:
            if time.monotonic() > deadline:
                return False
            time.sleep(0.02)
        return True

    def stop(self) -> int:
        """SIGINT, wait, SIGTERM, wait, SIGKILL (the whole group); reap; return the exit code."""
        if self.proc.returncode is None:
            for sig, timeout in (
                (signal.SIGINT, self.spec.sigint_timeout),
                (signal.SIGTERM, self.spec.sigterm_timeout),
            ):
                if self.exit_code() is not None:
                    break
                self._signal_group(sig)
                if self._wait(timeout):
                    break
                log.warning(
                    "%s (pid %d) ignored %s for %.1f s, escalating",
                    self.spec.name,
                    self.pid,
                    signal.Signals(sig).name,
                    timeout,
                )
            self._signal_group(
                signal.SIGKILL
            )  # also sweeps grandchildren, before reaping the leader
            self.proc.wait()
        self._reader.join(timeout=2.0)
        return int(self.proc.returncode)


@dataclass
class ProcessGroup:
    """All nodes of one run; a context manager. `stop_all` is idempotent and registered atexit."""

    log_dir: Path
    env: dict[str, str]
    on_line: LineCallback = lambda name, line: None
    nodes: dict[str, NodeProcess] = field(default_factory=dict)

    def __enter__(self) -> ProcessGroup:
        """Register the atexit sweep."""
        atexit.register(self.stop_all)
        return self

    def __exit__(self, *exc: object) -> None:
        """Stop every node."""
        self.stop_all()
        atexit.unregister(self.stop_all)

    def start(self, spec: NodeSpec, ready_timeout: float = 30.0, wait: bool = True) -> NodeProcess:
        """Start `spec` (log to log_dir/NAME.log) and (`wait`) wait for its ready line if any."""
        node = NodeProcess(spec, self.log_dir / f"{spec.name}.log", self.env, self.on_line)
        self.nodes[spec.name] = node
        if wait:
            self.wait_ready([spec.name], ready_timeout)
        return node

    def wait_ready(self, names: list[str], timeout: float = 30.0) -> None:
        """Wait until each node of `names` printed its ready line (NodeFailed if one cannot)."""
        deadline = time.monotonic() + timeout
        for name in names:
            node = self.nodes[name]
            if not node.wait_ready(max(deadline - time.monotonic(), 0.0)):
                raise NodeFailed(
                    name,
                    node.exit_code(),
                    node.tail(),
                    f"not ready after {timeout:.0f} s" if node.exit_code() is None else "",
                )

    def first_exited(self, skip: Collection[str] = ()) -> NodeProcess | None:
        """A node not in `skip` that has exited (in start order), or None."""
        return next(
            (n for k, n in self.nodes.items() if k not in skip and n.exit_code() is not None),
            None,
        )

    def stop_all(self, last: tuple[str, ...] = ()) -> dict[str, int]:
        """Stop every node in parallel, those in `last` after all others; returns exit codes."""
        codes: dict[str, int] = {}
        first = [n for k, n in self.nodes.items() if k not in last]
        then = [self.nodes[k] for k in last if k in self.nodes]
        for batch in (first, then):
            threads = [
                threading.Thread(target=lambda n=n: codes.__setitem__(n.spec.name, n.stop()))
                for n in batch
            ]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
        return codes


def exit_description(code: int | None) -> str:
    """'exited with code N' or 'killed by SIGNAME' (negative codes)."""
    if code is not None and code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exited with code {code}"


class NodeFailed(Exception):
    """A node exited early or never became ready.

    Attributes:
        node: its name.  code: exit code (None: still running).  tail: last output lines.
    """

    def __init__(self, node: str, code: int | None, tail: str, why: str = "") -> None:
        """Build it (see the class docstring)."""
        how = why or exit_description(code)
        super().__init__(f"node '{node}' {how} before the end of the run; last output:\n{tail}")
        self.node, self.code, self.tail = node, code, tail


def allocate_domain_id(
    lock_dir: Path = Path("/tmp"), lo: int = 1, hi: int = 100
) -> tuple[int, int]:
    """A ROS_DOMAIN_ID no other walkman run on this machine holds, and the fd of its lock file.

    Starts from the pid (so parallel runs spread out) and takes the first id whose lock file
    (`walkman-ros-domain-ID.lock`) can be locked exclusively; the lock lasts while the fd is open.
    The environment variable WALKMAN_ROS_DOMAIN_ID forces one id (e.g. to watch with ROS tools).
    """
    forced = os.environ.get("WALKMAN_ROS_DOMAIN_ID")
    n = 1 if forced else hi - lo + 1
    for i in range(n):
        domain = int(forced) if forced else lo + (os.getpid() + i) % n
        fd = os.open(lock_dir / f"walkman-ros-domain-{domain}.lock", os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, fd
        except BlockingIOError:
            os.close(fd)
    raise RuntimeError(f"all ROS domain ids {lo}..{hi} are held by other walkman runs")


def node_environment(domain_id: int, ros_log_dir: Path) -> dict[str, str]:
    """The environment of every node.

    Its own DDS domain, localhost discovery, the graph's Fast DDS profile (walkman_msgs_py.dds),
    unbuffered plain logs.
    """
    from walkman_msgs_py import dds

    env = dict(os.environ)
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; conflicts with the range below
    env.update(dds.environment(env))
    env.update(
        ROS_DOMAIN_ID=str(domain_id),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        PYTHONUNBUFFERED="1",
        RCUTILS_COLORIZED_OUTPUT="0",
        ROS_LOG_DIR=str(ros_log_dir),
        RCUTILS_CONSOLE_OUTPUT_FORMAT="[{severity}] [{name}]: {message}",
    )
    return env
