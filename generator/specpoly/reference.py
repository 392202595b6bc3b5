"""`specpoly reference`: the deterministic image against independent brute-force estimators.

Caustics are checked against a photon map (photons traced from the lights by plain ray casting,
density-estimated at the same shading points); glints against small spherical lights of the same
power hit by supersampled camera rays. Neither uses the solver, the pruning hierarchy or the
generalised geometry term. Direct light is left out of both images so that only what the
specular chains carry is compared. Both estimators blur a little (the photon radius, the light's
size), so errors are measured on regions: blocks of pixels, compared by their sums.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console

from . import image_io
from .render import make_renderer
from .scene.model import Scene


@dataclass
class ReferenceSettings:
    """How hard the reference works.

    Attributes:
        photons: photons per light, aimed at the specular surfaces.
        radius: photon density-estimation radius (0: 1/200 of the scene's extent).
        light_radius: glints: radius of the spherical stand-in for each point light (0: no
            glint reference; the deterministic glints are left out instead).
        samples: glints: camera samples per pixel along each axis.
        block: region size in pixels.
        threshold: a region counts when its reference sum exceeds this fraction of the largest.
        seed: photon random seed.
    """

    photons: int = 4_000_000
    radius: float = 0.0
    light_radius: float = 0.0
    samples: int = 1
    block: int = 16
    threshold: float = 0.05
    seed: int = 1


def region_errors(
    deterministic: np.ndarray,
    reference: np.ndarray,
    block: int,
    threshold: float,
    interior: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Relative error of block sums over the blocks that carry light.

    With `interior`, only blocks wholly inside lit surfaces count: at silhouettes the photon
    kernel reaches across edges. Glints are isolated pixels, so their check counts every block.

    Returns:
        (errors per counted region, a per-pixel map of them with NaN elsewhere).
    """
    h, w = reference.shape[:2]
    lum_d = deterministic.sum(axis=2)
    lum_r = reference.sum(axis=2)
    bh, bw = h // block, w // block
    crop = (slice(0, bh * block), slice(0, bw * block))
    sums_d = lum_d[crop].reshape(bh, block, bw, block).sum(axis=(1, 3))
    sums_r = lum_r[crop].reshape(bh, block, bw, block).sum(axis=(1, 3))
    inside = (lum_d[crop] > 0).reshape(bh, block, bw, block).all(axis=(1, 3))
    counted = (
        sums_r > threshold * sums_r.max() if sums_r.max() > 0 else np.zeros(inside.shape, bool)
    )
    if interior:
        counted &= inside
    errors = np.full(sums_r.shape, np.nan)
    errors[counted] = np.abs(sums_d[counted] / sums_r[counted] - 1)
    return errors[counted], np.kron(errors, np.ones((block, block)))


def compare(scene: Scene, source: str, settings: ReferenceSettings, threads: int = 0,
            console: Console | None = None) -> dict[str, Any]:  # fmt: skip
    """Renders both images and measures their agreement per region."""
    renderer, _ = make_renderer(
        scene,
        source,
        direct_light=False,
        # Glints are splatted exactly; only the sphere-light reference needs supersampling.
        samples=1 if settings.light_radius > 0 else settings.samples,
    )
    begin = time.perf_counter()
    deterministic = renderer.render(threads=threads)
    seconds_deterministic = time.perf_counter() - begin
    if console:
        console.print(f"deterministic: {seconds_deterministic:.1f} s; tracing photons")
    begin = time.perf_counter()
    reference = renderer.render_reference(
        photons=settings.photons,
        radius=settings.radius,
        light_radius=settings.light_radius,
        samples=settings.samples,
        seed=settings.seed,
        threads=threads,
    )
    seconds_reference = time.perf_counter() - begin
    det = deterministic["image"]
    errors, error_map = region_errors(
        det, reference["image"], settings.block, settings.threshold, settings.light_radius <= 0
    )
    return {
        "deterministic": det,
        "reference": reference["image"],
        "error_map": error_map,
        "summary": {
            "scene": scene.name,
            "width": scene.camera.width,
            "height": scene.camera.height,
            "photons": settings.photons,
            "photons_stored": int(reference["photons_stored"]),
            "photon_radius": float(reference["photon_radius"]),
            "light_radius": settings.light_radius,
            "samples": settings.samples,
            "block": settings.block,
            "regions": int(errors.size),
            "median_region_error": float(np.median(errors)) if errors.size else 0.0,
            "max_region_error": float(errors.max()) if errors.size else 0.0,
            "total_ratio": float(det.sum() / reference["image"].sum())
            if reference["image"].sum() > 0
            else 0.0,
            "seconds_deterministic": seconds_deterministic,
            "seconds_reference": seconds_reference,
        },
    }


def write_comparison(prefix: Path, result: dict[str, Any]) -> list[Path]:
    """Writes both EXRs, the JSON summary and a side-by-side PNG with the region errors."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    prefix.parent.mkdir(parents=True, exist_ok=True)
    det, ref = result["deterministic"], result["reference"]
    paths = [prefix.with_name(prefix.name + s) for s in ("-specpoly.exr", "-reference.exr")]
    image_io.write_exr(paths[0], det)
    image_io.write_exr(paths[1], ref)
    exposure = image_io.auto_exposure(ref)
    s = result["summary"]
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.3))
    axes[0].imshow(image_io.tonemap(det, exposure))
    axes[0].set_title("specpoly (deterministic)")
    axes[1].imshow(image_io.tonemap(ref, exposure))
    axes[1].set_title("reference (brute force)")
    shown = axes[2].imshow(result["error_map"] * 100, cmap="magma", vmin=0, vmax=10)
    axes[2].set_title(
        f"region error %: median {100 * s['median_region_error']:.2f}, "
        f"max {100 * s['max_region_error']:.2f}"
    )
    fig.colorbar(shown, ax=axes[2], fraction=0.046)
    for a in axes:
        a.set_axis_off()
    fig.suptitle(f"{s['scene']}: {s['regions']} regions of {s['block']}x{s['block']} pixels")
    fig.tight_layout()
    png = prefix.with_name(prefix.name + "-compare.png")
    fig.savefig(png, dpi=90)
    plt.close(fig)
    summary = prefix.with_name(prefix.name + ".json")
    image_io.write_json(summary, s)
    return [*paths, png, summary]
