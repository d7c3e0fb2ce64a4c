"""The benchmarks' launcher: a ROS master on a free port, launch files run headless,
and everything they started stopped afterwards.

Tests do not use this: they are rostest files (catkin_ws/src/erazem_tests), where
rostest starts the master and the nodes. A benchmark is not a pass/fail test: it
runs several worlds or configurations one after the other from one process
(bench_navigation's worlds, bench_sim's image sizes) and reads the node processes'
CPU times from /proc by pid (bench_system), which needs the processes it started;
roslaunch's own API gives neither a per-run master on a free port nor those pids.

    master = RosMaster(sim_time=True).start()
    sim = master.roslaunch("launch/sim.launch", world="default")
    ...
    master.stop()
"""

from __future__ import annotations

import ctypes
import os
import signal
import socket
import subprocess
import tempfile
import time
import xmlrpc.client
from dataclasses import dataclass
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
_PR_SET_PDEATHSIG = 1


def free_port() -> int:
    """A TCP port that nobody listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def die_with_parent() -> None:
    """preexec_fn: own process group (session), and SIGTERM when the parent process dies."""
    os.setsid()
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


def descendants(pid: int) -> list[int]:
    """All live descendants of a process (roslaunch puts each node in its own session,
    so killing roslaunch's process group does not reach them)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, frontier = [], [pid]
    while frontier:
        for child in children.get(frontier.pop(), []):
            found.append(child)
            frontier.append(child)
    return found


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def processes_with_env_under(name: str, folder: Path) -> list[int]:
    """Live processes (other than this one) whose environment variable `name` is a path in
    `folder`: a mission's nodes carry its ROS_HOME even once re-parented away from its tree."""
    prefix = str(Path(folder).resolve())
    found = []
    for environ in Path("/proc").glob("[0-9]*/environ"):
        try:
            entries = environ.read_bytes().split(b"\0")
        except OSError:  # gone, or another user's
            continue
        for entry in entries:
            key, _, value = entry.decode(errors="replace").partition("=")
            if key == name and (value == prefix or value.startswith(prefix + os.sep)):
                if int(environ.parent.name) != os.getpid():
                    found.append(int(environ.parent.name))
                break
    return found


def kill_processes_with_env_under(name: str, folder: Path) -> int:
    """SIGKILL every process `processes_with_env_under` finds; how many there were."""
    pids = processes_with_env_under(name, folder)
    for pid in pids:
        _kill(pid)
    return len(pids)


def kill_process_tree(pid: int) -> None:
    """SIGKILL a process and every process it started (listed first: once the parent is
    dead its children are re-parented and can no longer be found from it)."""
    tree = descendants(pid)
    for member in [pid, *tree]:
        _kill(member)


@dataclass
class DeadlinedRun:
    """What a command run by `run_with_deadline` left: exit status, output, whether it hung."""

    returncode: int | None
    stdout: str
    stderr: str
    timed_out: bool
    timeout_s: float

    def killed_note(self) -> str:
        """' (killed after N wall s)' for a run that hit its deadline, '' for one that ended."""
        return f" (killed after {self.timeout_s:.0f} wall s)" if self.timed_out else ""

    def last_words(self) -> str:
        """The last line the command wrote to stderr (or stdout), for a one-line failure reason."""
        lines = (self.stderr.strip() or self.stdout.strip()).splitlines()
        return lines[-1] if lines else ""


def run_with_deadline(argv: list[str], timeout_s: float, **popen_kwargs) -> DeadlinedRun:
    """Run `argv` to its end or for `timeout_s` wall seconds, capturing its text output.

    subprocess.run's timeout kills only the direct child: a benchmark's child that
    hangs would leave its roscore, roslaunch and nodes running, and they would slow
    every later run. Here the whole process tree is killed, and the output written
    before the deadline is kept so the caller can say why.
    """
    child = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen_kwargs)
    try:
        stdout, stderr = child.communicate(timeout=timeout_s)
        return DeadlinedRun(child.returncode, stdout, stderr, timed_out=False, timeout_s=timeout_s)
    except subprocess.TimeoutExpired:
        kill_process_tree(child.pid)
    try:
        stdout, stderr = child.communicate(timeout=10.0)
    except subprocess.TimeoutExpired as still_open:  # a process that left the tree holds the pipes
        stdout, stderr = (_text(still_open.output), _text(still_open.stderr))
    return DeadlinedRun(child.poll(), stdout, stderr, timed_out=True, timeout_s=timeout_s)


def _text(output: bytes | str | None) -> str:
    return output.decode(errors="replace") if isinstance(output, bytes) else output or ""


class ManagedProcess:
    """A child process in its own process group, stopped with SIGINT, then SIGKILL."""

    def __init__(self, argv: list[str], env: dict[str, str], log_path: Path):
        self.argv = argv
        self.log_path = log_path
        self._log = open(log_path, "wb")
        self.popen = subprocess.Popen(
            argv, env=env, stdout=self._log, stderr=subprocess.STDOUT, preexec_fn=die_with_parent
        )

    @property
    def pid(self) -> int:
        return self.popen.pid

    def alive(self) -> bool:
        return self.popen.poll() is None

    def log_tail(self, lines: int = 40) -> str:
        self._log.flush()
        text = self.log_path.read_text(errors="replace").splitlines()
        return "\n".join(text[-lines:])

    def stop(self, grace_s: float = 8.0) -> None:
        """Interrupt the whole process group; kill it, and every process it started
        (nodes in sessions of their own included), if it does not end in time."""
        started = descendants(self.popen.pid)
        if self.alive():
            try:
                os.killpg(self.popen.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
            try:
                self.popen.wait(grace_s)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.popen.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        leftovers = [pid for pid in started + descendants(self.popen.pid) if Path(f"/proc/{pid}").exists()]
        if leftovers:
            time.sleep(1.0)  # nodes interrupted by roslaunch may still be shutting down
            for pid in leftovers:
                _kill(pid)
        try:
            self.popen.wait(2.0)
        except subprocess.TimeoutExpired:
            pass
        self._log.close()


class RosMaster:
    """``roscore`` on a free port with its own log folder."""

    def __init__(self, sim_time: bool = True, log_dir: Path | None = None):
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}/"
        self.log_dir = Path(log_dir or tempfile.mkdtemp(prefix="erazem-ros-"))
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.env = dict(os.environ)
        self.env.update(
            ROS_MASTER_URI=self.uri,
            ROS_IP="127.0.0.1",
            ROS_LOG_DIR=str(self.log_dir),
            ROS_HOME=str(self.log_dir),
            PYTHONUNBUFFERED="1",
        )
        self.env.pop("ROS_HOSTNAME", None)
        self.sim_time = sim_time
        self.process: ManagedProcess | None = None
        self.launched: list[ManagedProcess] = []

    def start(self, timeout_s: float = 20.0, tries: int = 3) -> RosMaster:
        """Start roscore and wait until it answers; on a port another run took meanwhile
        (free_port's answer is only true when it is given), try again on a new port."""
        for attempt in range(tries):
            self.process = ManagedProcess(
                ["roscore", "-p", str(self.port)],
                self.env,
                self.log_dir / ("roscore.log" if attempt == 0 else f"roscore-{attempt}.log"),
            )
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline:
                if not self.process.alive():
                    break
                if self.responds() and self.owns_master():
                    if self.sim_time:
                        self.set_param("/use_sim_time", True)
                    return self
                time.sleep(0.2)
            else:
                self.stop()
                raise RuntimeError(f"roscore did not answer on {self.uri} within {timeout_s} s")
            tail = self.process.log_tail()
            self.process.stop()
            if attempt + 1 == tries:
                raise RuntimeError(f"roscore exited early on {tries} ports, the last time:\n{tail}")
            self._use_port(free_port())
        raise AssertionError("unreachable")

    def _use_port(self, port: int) -> None:
        self.port = port
        self.uri = f"http://127.0.0.1:{port}/"
        self.env["ROS_MASTER_URI"] = self.uri

    def owns_master(self) -> bool:
        """True when the master answering on this port is the one this roscore started (not
        another run's, which would mean the two runs share their topics)."""
        try:
            pid = self.master_pid()
        except OSError:
            return False
        return self.process is not None and pid in descendants(self.process.pid)

    def responds(self) -> bool:
        try:
            code, _, _ = xmlrpc.client.ServerProxy(self.uri).getPid("/bench_launcher")
            return code == 1
        except OSError:
            return False

    def master_pid(self) -> int:
        _, _, pid = xmlrpc.client.ServerProxy(self.uri).getPid("/bench_launcher")
        return int(pid)

    def set_param(self, name: str, value) -> None:
        xmlrpc.client.ServerProxy(self.uri).setParam("/bench_launcher", name, value)

    def roslaunch(self, launch_file: str, **args) -> ManagedProcess:
        """Start ``roslaunch <file> key:=value ...`` against this master."""
        path = Path(launch_file)
        if not path.is_absolute():
            path = REPO_ROOT / path
        if not path.exists():
            raise FileNotFoundError(f"launch file not found: {path}")
        argv = ["roslaunch", "--wait", str(path)]
        argv += [f"{key}:={_launch_value(value)}" for key, value in args.items()]
        log = self.log_dir / f"roslaunch-{path.stem}-{len(self.launched)}.log"
        proc = ManagedProcess(argv, self.env, log)
        self.launched.append(proc)
        return proc

    def run_node(self, argv: list[str], name: str) -> ManagedProcess:
        """Start any command (a node script) against this master."""
        proc = ManagedProcess(argv, self.env, self.log_dir / f"{name}.log")
        self.launched.append(proc)
        return proc

    def stop(self) -> None:
        for proc in reversed(self.launched):
            proc.stop()
        self.launched.clear()
        if self.process is not None:
            self.process.stop()


def _launch_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def final_task_args(world, out: Path, **overrides) -> dict:
    """final_task.launch arguments for `world` with run folder `out`: the world's robot pose as the
    localiser's start estimate (as an operator gives amcl one), brain.json and speech/ in `out`."""
    return {
        "world": str(world.path),
        "initial_x": world.robot.x,
        "initial_y": world.robot.y,
        "initial_yaw": world.robot.yaw,
        "memory_file": str(Path(out) / "brain.json"),
        "speech_dir": str(Path(out) / "speech"),
        **overrides,
    }
