"""Frames split into tiles, rendered as Dask tasks by the C++ renderer and put back together.

The scene goes to the cluster once, as the result of one task (``scene-<digest>``) that every
tile depends on: each worker fetches it once, before its first tile. Unlike scattered data, a
task result that is lost with its worker is computed again from the task, so no worker death
can lose the scene. Each tile is a pure task (the same inputs give the same pixels), so the
scheduler may run it again on another worker when its worker dies.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from distributed import Client, Future, KilledWorker, get_worker
from rich.console import Console

from ..render import RenderResult, check_chains, combine_tile_stats, frame_stats
from ..scene.model import Scene
from . import tiles as tiling
from .cluster import WorkersLost, worker_threads
from .progress import ProgressHook, completed
from .scene_payload import ScenePayload, cached_renderer

# Each call of the renderer costs tens of milliseconds besides its pixels (the binding polls for
# progress, and every tile repeats the frame's glint search), so tiles are large; 1024x1024 is
# 16 tiles, enough to keep a few workers busy and to lose little when one dies.
DEFAULT_TILE_SIZE = 256


@dataclass(frozen=True)
class TileResult:
    """What one tile task sends back.

    Attributes:
        frame: the frame it belongs to.
        tile: its pixels, (x0, y0, x1, y1).
        image: (y1 - y0) x (x1 - x0) x 3 float32.
        stats: the renderer's statistics of the tile.
        seconds_setup: the renderer's setup, when this task built it; else None.
        worker: the address of the worker that rendered it.
    """

    frame: int
    tile: tiling.Tile
    image: np.ndarray
    stats: dict[str, Any]
    seconds_setup: float | None
    worker: str


def scene_task(payload: ScenePayload) -> ScenePayload:
    """The task whose result is the scene on the cluster (see the module docstring)."""
    return payload


def render_tile(
    payload: ScenePayload, frame: int, camera: dict[str, Any], tile: tiling.Tile
) -> TileResult:
    """Renders one tile of one frame on a worker, with the worker's threads.

    Raises:
        RenderError: the worker cannot render the scene (e.g. a chain without kernels there).
    """
    renderer, setup = cached_renderer(payload, camera)
    worker = get_worker()
    out = renderer.render(tile=tile, threads=worker.state.nthreads)
    return TileResult(frame, tile, out["image"], out["stats"], setup, worker.address)


@dataclass
class _Frame:
    """The tiles of one frame that have come back so far."""

    scene: Scene
    parts: list[TileResult] = field(default_factory=list)


def render_frames(
    client: Client,
    scene: Scene,
    source: str,
    frames: Sequence[int] | None = None,
    tile_size: int = DEFAULT_TILE_SIZE,
    console: Console | None = None,
    on_progress: ProgressHook | None = None,
) -> Iterator[tuple[int, RenderResult]]:
    """Renders frames on the cluster; yields (frame, result) as each frame is complete.

    Every tile of every frame is a task from the start, so frames spread over the workers and
    one progress bar covers them all. Each frame's image equals ``render(scene.at_frame(k))``
    on one machine, pixel for pixel: the renderer is deterministic and computes every pixel,
    and every glint, on its own (glints are kept by the tile that holds their pixel).

    Args:
        client: a client of the cluster.
        scene: the scene; frames come from its camera path.
        source: how the user named the scene, for messages.
        frames: the frames to render (default: all of the scene's).
        tile_size: tile edge in pixels.
        console: where the progress bar goes (None: none).
        on_progress: told (tiles finished, tiles in all) after each tile.

    Raises:
        RenderError: a chain has no kernel, or a worker cannot render the scene.
        WorkersLost: a tile's workers kept dying (the scheduler's allowed failures).
    """
    begin = time.perf_counter()
    # Once each, in order: a frame named twice would get twice its tiles.
    frames = list(dict.fromkeys(scene.frames() if frames is None else frames))
    if not frames:
        return
    payload = ScenePayload.of(scene, source)
    check_chains(payload.data["chains"], source)
    width, height = scene.camera.width, scene.camera.height
    tiles = tiling.split(width, height, tile_size)
    workers, threads = worker_threads(client)

    on_cluster = client.submit(scene_task, payload, key=f"scene-{payload.digest}")
    pending: dict[int, _Frame] = {}
    futures: list[Future] = []
    for frame in frames:
        still = scene.at_frame(frame)
        pending[frame] = _Frame(still)
        camera = still.camera.to_runtime()
        futures += [client.submit(render_tile, on_cluster, frame, camera, t) for t in tiles]

    shown = f"{len(frames)} frames" if len(frames) > 1 else f"frame {frames[0]}"
    description = f"render {scene.name} {width}x{height}, {shown}, {workers} workers"
    try:
        for _, part in completed(futures, console, description, on_progress):
            into = pending[part.frame]
            into.parts.append(part)
            if len(into.parts) == len(tiles):
                del pending[part.frame]
                yield part.frame, _assembled(into, payload, tiles, begin, threads, workers)
    except KilledWorker as error:
        raise WorkersLost(f"workers kept dying while rendering ({error})") from None
    finally:
        client.cancel([*futures, on_cluster])


def _assembled(
    frame: _Frame,
    payload: ScenePayload,
    tiles: list[tiling.Tile],
    begin: float,
    threads: int,
    workers: int,
) -> RenderResult:
    """A whole frame from its tiles, with statistics summed over them."""
    parts = sorted(frame.parts, key=lambda p: (p.tile[1], p.tile[0]))
    image = tiling.assemble(
        frame.scene.camera.width, frame.scene.camera.height, ((p.tile, p.image) for p in parts)
    )
    stats = frame_stats(
        frame.scene,
        payload.data,
        combine_tile_stats([p.stats for p in parts]),
        time.perf_counter() - begin,
        sum(p.seconds_setup or 0.0 for p in parts),
        threads,
        interrupted=False,
    )
    stats["distributed"] = {
        "workers": workers,
        "tiles": len(tiles),
        "tile_size": max(max(t[2] - t[0], t[3] - t[1]) for t in tiles),
        "renderer_builds": sum(p.seconds_setup is not None for p in parts),
        "workers_used": len({p.worker for p in parts}),
    }
    return RenderResult(image, stats, False, list(frame.scene.warnings))
