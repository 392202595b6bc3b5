"""`specpoly render`: a scene through the C++ renderer, with progress, into EXR, PNG and JSON."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TaskProgressColumn, TextColumn, TimeRemainingColumn

from . import image_io, runtime
from .scene.model import Scene

PHASES = ("camera", "pruning", "solving", "validation", "glints")


class RenderError(Exception):
    """A scene the renderer cannot take (a chain without kernels, a bad field)."""


@dataclass
class RenderResult:
    """An image (linear RGB, H x W x 3) and what it took."""

    image: np.ndarray
    stats: dict[str, Any]
    interrupted: bool = False
    warnings: list[str] = field(default_factory=list)


def _totals(*groups: dict[str, dict[str, int]]) -> dict[str, int]:
    keys = ("tuples_all", "tuples_tested", "tuples_solved", "paths_found", "paths_valid")
    return {k: int(sum(c[k] for g in groups for c in g.values())) for k in keys}


def check_chains(chains: list[str], source: str) -> None:
    """Checks that every chain of a scene has a built kernel.

    Args:
        chains: the scene's chains (``Scene.to_runtime()["chains"]``).
        source: How the user named the scene, for the message on how to generate them.

    Raises:
        RenderError: naming the missing chains and the command that generates them.
    """
    missing = runtime.load().missing_chains(chains)
    if missing:
        raise RenderError(
            f"{source}: chain type(s) {', '.join(missing)} needed by the scene have no built "
            f"kernel; generate and build them with: specpoly generate --scene {source}"
        )


def renderer_for(
    data: dict[str, Any], source: str, dielectric_reflection: bool, **settings: Any
) -> Any:
    """The C++ renderer of a flattened scene (``Scene.to_runtime()``).

    Raises:
        RenderError: a chain has no built kernel, or the runtime rejects a field.
    """
    check_chains(data["chains"], source)
    try:
        return runtime.load().Renderer(
            data, dielectric_reflection=dielectric_reflection, **settings
        )
    except ValueError as error:
        raise RenderError(f"{source}: {error}") from None


def make_renderer(scene: Scene, source: str, **settings: Any) -> tuple[Any, dict[str, Any]]:
    """The C++ renderer for a scene and the flat scene it got.

    It checks first that the scene's chains have kernels.

    Args:
        scene: The loaded scene.
        source: How the user named it, for the message on how to generate missing kernels.
        **settings: further keyword arguments of the runtime's Renderer (direct_light, ...).

    Raises:
        RenderError: a chain has no built kernel, or the runtime rejects a field.
    """
    data = scene.to_runtime()
    return renderer_for(data, source, scene.dielectric_reflection, **settings), data


def combine_tile_stats(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """The renderer's statistics of a whole frame from those of its tiles.

    Counts and thread-seconds add up, with one exception: every tile repeats the frame's glint
    search (and keeps the glints that land in it), so the glint tuple counts are the same in
    every tile and are taken once. ``glint_paths`` counts the glints kept, so it adds up.

    Args:
        parts: the ``stats`` of ``Renderer.render`` for tiles that cover the frame once.
    """
    scalars = [f"seconds_{p}" for p in PHASES] + ["pixels", "shading_points", "glint_paths"]
    out: dict[str, Any] = {k: sum(part[k] for part in parts) for k in scalars}
    caustics: dict[str, dict[str, int]] = {}
    for part in parts:
        for chain, counts in part["caustics"].items():
            into = caustics.setdefault(chain, dict.fromkeys(counts, 0))
            for k, v in counts.items():
                into[k] += v
    out["caustics"] = caustics
    out["glints"] = {chain: dict(c) for chain, c in parts[0]["glints"].items()} if parts else {}
    return out


def frame_stats(
    scene: Scene,
    data: dict[str, Any],
    raw: dict[str, Any],
    seconds: float,
    seconds_setup: float,
    threads: int,
    interrupted: bool,
) -> dict[str, Any]:
    """The JSON statistics of one rendered frame.

    Args:
        scene: the scene as rendered (its camera gives the frame size).
        data: its flattened form (chains and triangles).
        raw: the renderer's ``stats`` (or ``combine_tile_stats`` of its tiles).
        seconds: wall time.
        seconds_setup: the renderer's setup time (Embree and pruning hierarchy).
        threads: the threads that rendered it.
        interrupted: whether the render stopped before the end.
    """
    caustics, glints = raw["caustics"], raw["glints"]
    totals = _totals(caustics, glints)
    return {
        "scene": scene.name,
        "width": scene.camera.width,
        "height": scene.camera.height,
        "threads": threads,
        "seconds": seconds,
        "seconds_setup": seconds_setup,
        "thread_seconds": {p: raw[f"seconds_{p}"] for p in PHASES},
        "chains": list(data["chains"]),
        "triangles": len(data["triangles"]),
        "skipped_triangles": scene.skipped_triangles,
        "pixels": raw["pixels"],
        "shading_points": raw["shading_points"],
        "glint_paths": raw["glint_paths"],
        "caustics": caustics,
        "glints": glints,
        **totals,
        "pruning_ratio": totals["tuples_solved"] / totals["tuples_all"]
        if totals["tuples_all"]
        else 0.0,
        "interrupted": interrupted,
    }


def render(
    scene: Scene,
    source: str,
    threads: int = 0,
    console: Console | None = None,
    tile: tuple[int, int, int, int] | None = None,
) -> RenderResult:
    """Renders a scene (or one tile of it) with a progress bar on `console` (None: silent)."""
    begin = time.perf_counter()
    renderer, data = make_renderer(scene, source)
    camera = scene.camera
    rows = camera.height if tile is None else tile[3] - tile[1]
    columns = [
        TextColumn("[bold]render[/] {task.description}"),
        BarColumn(),
        TaskProgressColumn(),
        TimeRemainingColumn(),
    ]
    with Progress(*columns, console=console, disable=console is None, transient=True) as bar:
        task = bar.add_task(f"{scene.name} {camera.width}x{camera.height}", total=rows)
        out = renderer.render(
            tile=tile,
            threads=threads,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )
        bar.update(task, completed=rows)
    interrupted = bool(out["interrupted"])
    stats = frame_stats(
        scene,
        data,
        out["stats"],
        time.perf_counter() - begin,
        renderer.seconds_setup,
        threads or os.cpu_count() or 1,
        interrupted,
    )
    return RenderResult(out["image"], stats, interrupted, list(scene.warnings))


def write_outputs(prefix: Path, result: RenderResult, exposure: float | None = None) -> list[Path]:
    """Writes PREFIX.exr, PREFIX.png and PREFIX.json; returns the paths."""
    prefix.parent.mkdir(parents=True, exist_ok=True)
    exr, png, stats = (prefix.with_name(prefix.name + ext) for ext in (".exr", ".png", ".json"))
    image_io.write_exr(exr, result.image)
    used = image_io.write_png(png, result.image, exposure)
    image_io.write_json(stats, {**result.stats, "exposure": used, "warnings": result.warnings})
    return [exr, png, stats]
