"""Render outputs: linear OpenEXR, a tone-mapped sRGB PNG, and the statistics JSON."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import OpenEXR
from PIL import Image

# Luminance percentile mapped to white by the automatic exposure: caustic peaks are orders of
# magnitude above the lit floor, so the maximum would leave everything else black.
AUTO_EXPOSURE_PERCENTILE = 99.0


def write_exr(path: Path, rgb: np.ndarray) -> None:
    """Writes linear float32 RGB (H, W, 3), zip-compressed."""
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}) as f:
        f.write(str(path))


def read_exr(path: Path) -> np.ndarray:
    """Reads the RGB channels written by `write_exr`."""
    with OpenEXR.File(str(path)) as f:
        return np.array(f.channels()["RGB"].pixels, dtype=np.float32)


def auto_exposure(rgb: np.ndarray) -> float:
    """A scale that maps the chosen percentile of the lit pixels' luminance to 1."""
    luminance = rgb @ np.array([0.2126, 0.7152, 0.0722])
    lit = luminance[luminance > 0]
    if lit.size == 0:
        return 1.0
    return 1.0 / float(np.percentile(lit, AUTO_EXPOSURE_PERCENTILE))


def tonemap(rgb: np.ndarray, exposure: float) -> np.ndarray:
    """Exposure, clamp and the sRGB transfer curve, as 8-bit."""
    x = np.clip(rgb * exposure, 0.0, 1.0)
    srgb = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.round(srgb * 255).astype(np.uint8)


def write_png(path: Path, rgb: np.ndarray, exposure: float | None = None) -> float:
    """Writes the tone-mapped image; returns the exposure used."""
    exposure = auto_exposure(rgb) if exposure is None else exposure
    Image.fromarray(tonemap(rgb, exposure), mode="RGB").save(path)
    return exposure


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Writes statistics with stable key order."""
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
