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
    native = runtime.load()
    data = scene.to_runtime()
    missing = native.missing_chains(data["chains"])
    if missing:
        raise RenderError(
            f"{source}: chain type(s) {', '.join(missing)} needed by the scene have no built "
            f"kernel; generate and build them with: specpoly generate --scene {source}"
        )
    try:
        renderer = native.Renderer(
            data, dielectric_reflection=scene.dielectric_reflection, **settings
        )
    except ValueError as error:
        raise RenderError(f"{source}: {error}") from None
    return renderer, data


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
    seconds = time.perf_counter() - begin
    s = out["stats"]
    chains = list(renderer.chains)
    caustics, glints = s["caustics"], s["glints"]
    totals = _totals(caustics, glints)
    stats: dict[str, Any] = {
        "scene": scene.name,
        "width": camera.width,
        "height": camera.height,
        "threads": threads or os.cpu_count(),
        "seconds": seconds,
        "seconds_setup": renderer.seconds_setup,
        "thread_seconds": {p: s[f"seconds_{p}"] for p in PHASES},
        "chains": chains,
        "triangles": len(data["triangles"]),
        "skipped_triangles": scene.skipped_triangles,
        "pixels": s["pixels"],
        "shading_points": s["shading_points"],
        "glint_paths": s["glint_paths"],
        "caustics": caustics,
        "glints": glints,
        **totals,
        "pruning_ratio": totals["tuples_solved"] / totals["tuples_all"]
        if totals["tuples_all"]
        else 0.0,
        "interrupted": bool(out["interrupted"]),
    }
    return RenderResult(out["image"], stats, bool(out["interrupted"]), list(scene.warnings))


def write_outputs(prefix: Path, result: RenderResult, exposure: float | None = None) -> list[Path]:
    """Writes PREFIX.exr, PREFIX.png and PREFIX.json; returns the paths."""
    prefix.parent.mkdir(parents=True, exist_ok=True)
    exr, png, stats = (prefix.with_name(prefix.name + ext) for ext in (".exr", ".png", ".json"))
    image_io.write_exr(exr, result.image)
    used = image_io.write_png(png, result.image, exposure)
    image_io.write_json(stats, {**result.stats, "exposure": used, "warnings": result.warnings})
    return [exr, png, stats]
