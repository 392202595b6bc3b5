"""The scene as sent to the workers, and each worker process's cache of built renderers.

A tile task gets the payload and the camera of its frame. Building the renderer (Embree BVH,
pruning hierarchy) costs more than a small tile, so each worker process builds it once per
scene and camera and keeps it for every later tile of that frame.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..render import renderer_for
from ..scene.model import Scene

# Renderers kept per worker process: a few frames of an animation that are still in flight.
CACHE_SIZE = 4


@dataclass(frozen=True)
class ScenePayload:
    """What a worker needs to build a scene's renderer.

    Attributes:
        data: the flattened scene (``Scene.to_runtime()``), with the still camera.
        dielectric_reflection: the renderer setting of the scene.
        source: how the user named the scene, for error messages.
        digest: a hash of ``data`` and the setting; the cache key of the renderers.
    """

    data: dict[str, Any]
    dielectric_reflection: bool
    source: str
    digest: str

    @classmethod
    def of(cls, scene: Scene, source: str) -> ScenePayload:
        """The payload of a loaded scene."""
        data = scene.to_runtime()
        return cls(
            data, scene.dielectric_reflection, source, digest(data, scene.dielectric_reflection)
        )


def digest(data: dict[str, Any], dielectric_reflection: bool) -> str:
    """A SHA-256 of a flattened scene: arrays by dtype, shape and bytes, the rest as JSON."""
    h = hashlib.sha256()
    for key in sorted(data):
        value = data[key]
        h.update(key.encode())
        if isinstance(value, np.ndarray):
            h.update(f"{value.dtype.str}{value.shape}".encode())
            h.update(np.ascontiguousarray(value).tobytes())
        else:
            h.update(json.dumps(value, sort_keys=True).encode())
    h.update(b"dielectric_reflection" if dielectric_reflection else b"")
    return h.hexdigest()


_renderers: OrderedDict[tuple[str, str], Any] = OrderedDict()
# Concurrent tasks of a multi-threaded worker wait for one build instead of each doing it.
_lock = threading.Lock()


def cached_renderer(payload: ScenePayload, camera: dict[str, Any]) -> tuple[Any, float | None]:
    """The renderer of the payload's scene seen by ``camera``, built at most once per process.

    Args:
        payload: the scene.
        camera: the frame's camera (``Camera.to_runtime()``).

    Returns:
        The renderer, and the seconds this call spent building it (None when it was cached).

    Raises:
        RenderError: the worker's runtime cannot render the scene.
    """
    key = (payload.digest, json.dumps(camera, sort_keys=True))
    with _lock:
        if key in _renderers:
            _renderers.move_to_end(key)
            return _renderers[key], None
        begin = time.perf_counter()
        renderer = renderer_for(
            {**payload.data, "camera": camera}, payload.source, payload.dielectric_reflection
        )
        _renderers[key] = renderer
        while len(_renderers) > CACHE_SIZE:
            _renderers.popitem(last=False)
        return renderer, time.perf_counter() - begin
