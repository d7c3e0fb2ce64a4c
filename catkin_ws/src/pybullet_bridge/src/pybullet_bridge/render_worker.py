"""Kinect renders in worker processes, so the simulator steps while a frame renders.

PyBullet holds Python's GIL for the whole of `getCameraImage` (about 45 ms at
640 x 480 with TinyRenderer, most of the bridge's CPU), so a thread cannot
overlap it with the physics steps and the publishing. Each worker builds the
same visual scene in its own PyBullet client from the same `World` and config
and renders one band of image rows (`kinect.band_projection`), so two workers
on two cores finish a frame in half the time. Each request carries everything
that can move in view (the camera pose, the arm's link capsules, rings that
have been moved), so every scene agrees at the frame's sim time. The workers
return PyBullet's image alone (`Kinect.render_scene`); the simulator adds the
floor and the room's lighting (`Kinect.shade`). The frame equals one rendered
in the simulator's own client but for the image's middle row, where
TinyRenderer's full-frame colours differ from any band's by a few levels, and
a pixel or two on triangle edges (depth agrees to 1e-4 m everywhere).

    pool = RenderPool(world, config, processes=2)
    pool.request(optical_pose, {("ring", 2): matrix, ("arm", 0): matrix})
    ...  # physics steps, publishing
    rgb, planar_depth = pool.result()
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time
import traceback
from multiprocessing.connection import Connection

import numpy as np
import pybullet as pb

from erazem_world.world import World
from pybullet_bridge.kinect import Kinect, with_usable_renderer
from pybullet_bridge.scene import build_arm, build_scene, move_body

START_TIMEOUT_S = 60.0  # building the scene (face textures) takes a few seconds on a loaded machine
RESULT_TIMEOUT_S = 30.0  # one render takes well under a second; longer means a worker is stuck


class RenderWorkerError(RuntimeError):
    """A render worker failed to start, died, or reported an error (its message says which)."""


def _serve(conn: Connection) -> None:
    """The worker process: build the scene it is sent, then render its band on request until told to stop."""
    try:
        world, config, rows = conn.recv()
        client = pb.connect(pb.DIRECT)
        kinect_config = with_usable_renderer(client, config.kinect)
        scene = build_scene(client, world, config.appearance, with_floor=False)
        scene.arm_bodies = build_arm(client, config.appearance, config.arm.capsule_lengths_m)
        kinect = Kinect(client, kinect_config, config.lighting, config.appearance.floor_rgba, False, 0)
        conn.send(("ready", kinect_config.renderer))
    except Exception:  # noqa: BLE001 - any failure is reported to the simulator, which names it
        conn.send(("error", traceback.format_exc()))
        return
    try:
        while True:
            try:
                message = conn.recv()
            except EOFError:  # the simulator is gone
                return
            if message[0] == "stop":
                return
            _, optical_pose, placements = message
            wall, cpu = time.monotonic(), time.process_time()
            try:
                for part, matrix in placements.items():
                    move_body(client, scene.body(*part), matrix)
                rgb, raw = kinect.render_scene(optical_pose, rows)
            except Exception:  # noqa: BLE001 - reported, the worker stays up for the next request
                conn.send(("error", traceback.format_exc()))
                continue
            conn.send(("done", (time.monotonic() - wall, time.process_time() - cpu)))
            conn.send_bytes(memoryview(np.ascontiguousarray(rgb)).cast("B"))
            conn.send_bytes(memoryview(np.ascontiguousarray(raw)).cast("B"))
    finally:
        pb.disconnect(client)
        scene.remove_textures()


class _Worker:
    """One worker process and its end of the socket pair."""

    def __init__(self, world: World, config, rows: tuple[int, int]):
        # a fresh interpreter (not a fork): no ROS threads, no PyBullet state, no re-run of the caller's script
        ours, theirs = socket.socketpair()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "pybullet_bridge.render_worker", str(theirs.fileno())],
            pass_fds=(theirs.fileno(),),
            stdin=subprocess.DEVNULL,
        )
        theirs.close()
        self.conn = Connection(ours.detach())
        self.rows = rows
        self.conn.send((world, config, rows))

    def receive(self, timeout_s: float, what: str):
        if not self.conn.poll(timeout_s):
            code = self.process.poll()
            raise RenderWorkerError(
                f"the Kinect render worker for rows {self.rows} gave no {what} reply in {timeout_s:.0f} s"
                + ("" if code is None else f" (it died, exit code {code})")
            )
        try:
            return self.conn.recv()
        except EOFError as exc:
            code = self.process.wait(timeout=5.0)
            raise RenderWorkerError(
                f"the Kinect render worker for rows {self.rows} died (exit code {code})"
            ) from exc

    def close(self) -> None:
        try:
            self.conn.send(("stop",))
        except (OSError, ValueError):
            pass
        try:
            self.process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.conn.close()


def row_bands(height: int, parts: int) -> list[tuple[int, int]]:
    """`parts` bands of consecutive rows covering an image of `height` rows, as equal as can be."""
    if not 1 <= parts <= height:
        raise ValueError(f"cannot split {height} image rows into {parts} bands")
    edges = np.linspace(0, height, parts + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]


class RenderPool:
    """Worker processes that render the Kinect's frames band by band for a `Simulator`."""

    def __init__(self, world: World, config, processes: int):
        self._width = config.kinect.width
        self._workers: list[_Worker] = []
        try:
            for rows in row_bands(config.kinect.height, processes):
                self._workers.append(_Worker(world, config, rows))
            replies = [worker.receive(START_TIMEOUT_S, "start") for worker in self._workers]
        except Exception:
            self.close()
            raise
        failed = [detail for kind, detail in replies if kind != "ready"]
        if failed:
            self.close()
            raise RenderWorkerError(f"a Kinect render worker could not build the scene:\n{failed[0]}")
        self.renderer = replies[0][1]
        self.pending = False
        self.rendered = 0
        self.waited_s = 0.0  # wall seconds `result` spent waiting for renders
        self.render_wall_s = self.render_cpu_s = 0.0  # the slowest band's wall, all bands' CPU

    def request(self, optical_pose: np.ndarray, placements: dict[tuple[str, int], np.ndarray]) -> None:
        """Start rendering from `optical_pose` with the moving bodies at `placements` (returns at once)."""
        if self.pending:
            raise RenderWorkerError("a render was requested before the last one was collected")
        message = ("render", np.asarray(optical_pose, dtype=float), placements)
        for worker in self._workers:
            try:
                worker.conn.send(message)
            except OSError as exc:
                code = worker.process.poll()
                raise RenderWorkerError(
                    f"the Kinect render worker for rows {worker.rows} died (exit code {code}): {exc}"
                ) from exc
        self.pending = True

    def result(self, timeout_s: float = RESULT_TIMEOUT_S) -> tuple[np.ndarray, np.ndarray]:
        """The requested `Kinect.render_scene` as fresh arrays (rgb H x W x 3 uint8, planar depth float32)."""
        if not self.pending:
            raise RenderWorkerError("no render was requested")
        self.pending = False
        start = time.monotonic()
        bands, walls, errors = [], [], []
        for worker in self._workers:  # every worker's reply is read, so none is left out of step
            kind, detail = worker.receive(timeout_s, "render")
            if kind != "done":
                errors.append(detail)
                continue
            first, end = worker.rows
            rgb = np.empty((end - first, self._width, 3), dtype=np.uint8)
            raw = np.empty((end - first, self._width), dtype=np.float32)
            worker.conn.recv_bytes_into(memoryview(rgb).cast("B"))
            worker.conn.recv_bytes_into(memoryview(raw).cast("B"))
            bands.append((rgb, raw))
            walls.append(detail[0])
            self.render_cpu_s += detail[1]
        self.waited_s += time.monotonic() - start
        if errors:
            raise RenderWorkerError(f"a Kinect render worker failed to render:\n{errors[0]}")
        self.rendered += 1
        self.render_wall_s += max(walls)
        if len(bands) == 1:
            return bands[0]
        return np.concatenate([b[0] for b in bands]), np.concatenate([b[1] for b in bands])

    def close(self) -> None:
        """Stop the workers (each also stops by itself when this process dies: its socket closes)."""
        for worker in self._workers:
            worker.close()
        self._workers = []


if __name__ == "__main__":
    # Ctrl-C in a terminal reaches the whole process group: the simulator stops this worker itself
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _serve(Connection(int(sys.argv[1])))
