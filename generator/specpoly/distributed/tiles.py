"""A frame split into tiles, and tiles put back into the frame."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

# Pixels [x0, x1) x [y0, y1), the renderer's tile convention.
Tile = tuple[int, int, int, int]


def split(width: int, height: int, size: int) -> list[Tile]:
    """Tiles of at most size x size pixels that cover the frame once, row by row.

    Raises:
        ValueError: for a non-positive frame or tile size.
    """
    if width <= 0 or height <= 0:
        raise ValueError(f"frame: must be positive, got {width}x{height}")
    if size <= 0:
        raise ValueError(f"tile size: must be positive, got {size}")
    return [
        (x, y, min(x + size, width), min(y + size, height))
        for y in range(0, height, size)
        for x in range(0, width, size)
    ]


def assemble(width: int, height: int, parts: Iterable[tuple[Tile, np.ndarray]]) -> np.ndarray:
    """The frame (H x W x 3, float32) from its tiles' images; missing tiles stay black.

    Raises:
        ValueError: for a tile outside the frame, an image of the wrong shape, or a pixel that
            two tiles cover (the tiles would not add up to one render).
    """
    frame = np.zeros((height, width, 3), np.float32)
    covered = np.zeros((height, width), bool)
    for (x0, y0, x1, y1), image in parts:
        if not (0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height):
            raise ValueError(f"tile {(x0, y0, x1, y1)}: outside the {width}x{height} frame")
        if image.shape != (y1 - y0, x1 - x0, 3):
            raise ValueError(f"tile {(x0, y0, x1, y1)}: image of shape {image.shape}")
        if covered[y0:y1, x0:x1].any():
            raise ValueError(f"tile {(x0, y0, x1, y1)}: overlaps another tile")
        covered[y0:y1, x0:x1] = True
        frame[y0:y1, x0:x1] = image
    return frame
