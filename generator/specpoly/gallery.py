"""`specpoly gallery`: every built-in scene rendered, with its time per phase and tuple counts.

It writes one PNG per scene and the markdown table of docs/rendering.md, so that the figures in
the docs are always what the renderer printed.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path

from rich.console import Console

from .render import PHASES, RenderResult, render, write_outputs
from .scene import load_scene

GALLERY_SCENES = ("pool", "ring", "slab", "glints")


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores"


def markdown(results: dict[str, RenderResult], images: dict[str, str]) -> str:
    """The tables of docs/rendering.md."""
    lines = [
        f"Machine: {_machine()}; all cores; double precision; default settings.",
        "",
        "| scene | size | triangles | chains | wall s | setup s | "
        + " | ".join(f"{p} s" for p in PHASES)
        + " | tuples | tested | solved | valid paths | solved / all |",
        "|---|---|---:|---|---:|---:|" + "---:|" * len(PHASES) + "---:|---:|---:|---:|---:|",
    ]
    for name, r in results.items():
        s = r.stats
        phases = " | ".join(f"{s['thread_seconds'][p]:.2f}" for p in PHASES)
        lines.append(
            f"| {name} | {s['width']}x{s['height']} | {s['triangles']} | {', '.join(s['chains'])} "
            f"| {s['seconds']:.2f} | {s['seconds_setup']:.3f} | {phases} | {s['tuples_all']:.3g} "
            f"| {s['tuples_tested']} | {s['tuples_solved']} | {s['paths_valid']} "
            f"| {s['pruning_ratio']:.2e} |"
        )
    lines += ["", "Phase times are thread-seconds (summed over threads); wall is elapsed.", ""]
    lines += [f"![{name}]({path})" for name, path in images.items()]
    return "\n".join(lines) + "\n"


def run_gallery(out: Path, markdown_path: Path | None, console: Console | None) -> None:
    """Renders every built-in scene into out/NAME.png (plus EXR and JSON)."""
    results: dict[str, RenderResult] = {}
    images: dict[str, str] = {}
    for name in GALLERY_SCENES:
        result = render(load_scene(name), name, 0, console)
        paths = write_outputs(out / name, result)
        results[name] = result
        png = paths[1]
        images[name] = os.path.relpath(png, markdown_path.parent) if markdown_path else str(png)
        if console:
            console.print(f"{name}: {result.stats['seconds']:.1f} s")
    if markdown_path:
        text = markdown_path.read_text() if markdown_path.exists() else ""
        begin, end = "<!-- gallery:begin -->", "<!-- gallery:end -->"
        table = f"{begin}\n{markdown(results, images)}{end}"
        if begin in text and end in text:
            text = text[: text.index(begin)] + table + text[text.index(end) + len(end) :]
        else:
            text += "\n" + table + "\n"
        markdown_path.write_text(text)
