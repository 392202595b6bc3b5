"""Scenes: the native JSON format, Mitsuba XML import, shapes, meshes and built-in scenes.

``load_scene("pool")`` gives a built-in scene, ``load_scene("scene.json")`` or
``load_scene("scene.xml")`` a file; ``Scene.to_runtime()`` flattens one for the renderer.
"""

from __future__ import annotations

from pathlib import Path

from .builtin import BUILTIN_SCENES, builtin_scene
from .chains import required_chains
from .errors import SceneError
from .json_scene import load_json
from .mitsuba import load_mitsuba
from .model import Camera, CameraKey, CameraPath, Material, Mesh, PointLight, Scene

__all__ = [
    "BUILTIN_SCENES",
    "Camera",
    "CameraKey",
    "CameraPath",
    "Material",
    "Mesh",
    "PointLight",
    "Scene",
    "SceneError",
    "load_scene",
    "required_chains",
]


def load_scene(name_or_path: str) -> Scene:
    """A built-in scene by name, or a scene file ending in .json (native) or .xml (Mitsuba).

    Raises:
        SceneError: for an unknown name, a missing file or bad content, naming it.
    """
    if name_or_path in BUILTIN_SCENES:
        return builtin_scene(name_or_path)
    suffix = Path(name_or_path).suffix.lower()
    if suffix == ".json":
        return load_json(Path(name_or_path), name_or_path)
    if suffix == ".xml":
        return load_mitsuba(Path(name_or_path), name_or_path)
    raise SceneError(
        f"{name_or_path}: not a built-in scene ({', '.join(BUILTIN_SCENES)}) "
        "nor a .json or .xml scene file"
    )
