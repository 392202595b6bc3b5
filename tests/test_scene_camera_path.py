"""Animated cameras: the JSON camera path, its interpolation, and one clear line for bad keys."""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

from specpoly.scene import CameraKey, SceneError, load_scene

SCENE = {
    "camera": {
        "up": [0, 0, 1],
        "width": 16,
        "height": 12,
        "path": [
            {"frame": 0, "origin": [0, -3, 2], "target": [0, 0, 0]},
            {"frame": 4, "origin": [1, -3, 2], "target": [0, 0, 0.5]},
            {"frame": 6, "origin": [1, -2, 2], "target": [0, 0, 0.5]},
        ],
    },
    "lights": [{"position": [0, 0, 3], "intensity": 5}],
    "materials": {"floor": {"type": "diffuse"}},
    "shapes": [{"type": "rectangle", "material": "floor"}],
}


def load(tmp_path, scene):
    path = tmp_path / "animated.json"
    path.write_text(json.dumps(scene, indent=2))
    return load_scene(str(path))


def test_a_path_is_interpolated_linearly_and_holds_still_outside(tmp_path):
    scene = load(tmp_path, SCENE)
    assert scene.frames() == range(0, 7)
    assert scene.camera.origin == (0.0, -3.0, 2.0)  # the still camera is the first key's
    assert scene.camera_at(2).origin == pytest.approx((0.5, -3.0, 2.0))
    assert scene.camera_at(2).target == pytest.approx((0.0, 0.0, 0.25))
    assert scene.camera_at(5).origin == pytest.approx((1.0, -2.5, 2.0))
    for key in SCENE["camera"]["path"]:
        # Keys are hit exactly, not up to rounding.
        assert scene.camera_at(key["frame"]).origin == tuple(map(float, key["origin"]))
    assert scene.camera_at(9) == scene.camera_at(6)
    still = scene.at_frame(5)
    assert still.camera_path is None and still.camera == scene.camera_at(5)
    assert still.to_runtime()["camera"]["origin"] == pytest.approx([1.0, -2.5, 2.0])
    assert still.camera.width == 16 and still.camera.up == (0.0, 0.0, 1.0)


def test_resizing_keeps_and_transforming_moves_the_path(tmp_path):
    scene = load(tmp_path, SCENE)
    assert scene.with_resolution(8, 8).camera_at(2).origin == scene.camera_at(2).origin
    m = np.eye(4)
    m[:3, 3] = [10, 0, 0]
    moved = scene.transformed(m)
    assert moved.camera_at(2).origin == pytest.approx((10.5, -3.0, 2.0))
    assert moved.camera_at(6).target == pytest.approx((10.0, 0.0, 0.5))


def test_a_still_scene_has_one_frame():
    pool = load_scene("pool")
    assert pool.camera_path is None and pool.frames() == range(1)
    assert pool.camera_at(7) == pool.camera


def test_with_camera_path_animates_a_built_in_scene():
    pool = load_scene("pool")
    keys = [
        CameraKey(0, pool.camera.origin, pool.camera.target),
        CameraKey(2, (0, -2, 3), (0, 0, 0)),
    ]
    animated = pool.with_camera_path(keys)
    assert animated.frames() == range(3) and animated.camera == pool.camera
    assert animated.camera_at(2).origin == (0, -2, 3)
    with pytest.raises(SceneError, match=r"^pool: camera.path\[1\].frame: frames must increase"):
        pool.with_camera_path([keys[1], keys[0]])
    with pytest.raises(SceneError, match=r"^pool: camera.path: needs at least one key"):
        pool.with_camera_path([])


def _path(i, **changes):
    scene = copy.deepcopy(SCENE)
    scene["camera"]["path"][i].update(changes)
    return scene


BAD = {
    "frames out of order": (_path(1, frame=0), "camera.path[1].frame: frames must increase"),
    "negative frame": (_path(0, frame=-1), "camera.path[0].frame: must be in [0, 9999]"),
    "frame too large": (_path(2, frame=10000), "camera.path[2].frame: must be in [0, 9999]"),
    "fractional frame": (_path(0, frame=0.5), "camera.path[0].frame: expected an integer"),
    "eye on the target": (
        _path(1, target=[1, -3, 2]),
        "camera.path[1].target: is the same point as origin",
    ),
    "unknown key": (_path(0, fov=30), "camera.path[0].fov: unknown key"),
    "missing target": (
        {**SCENE, "camera": {"path": [{"frame": 0, "origin": [0, 0, 1]}]}},
        "camera.path[0]: missing required key 'target'",
    ),
    "empty path": (
        {**SCENE, "camera": {"path": []}},
        "camera.path: expected at least 1 element(s)",
    ),
    "origin beside a path": (
        {**SCENE, "camera": {**SCENE["camera"], "origin": [0, 0, 1]}},
        "camera.origin: not allowed with a path",
    ),
    "eye through the target between keys": (
        {
            **SCENE,
            "camera": {
                "path": [
                    {"frame": 0, "origin": [0, -3, 2], "target": [0, 0, 0]},
                    {"frame": 4, "origin": [0, 3, -2], "target": [0, -6, 4]},
                ]
            },
        },
        "camera.path[1]: at frame 1 the camera's target is the same point as origin",
    ),
}


@pytest.mark.parametrize("name", BAD)
def test_bad_camera_paths_name_the_line_and_field(tmp_path, name):
    scene, message = BAD[name]
    with pytest.raises(SceneError) as error:
        load(tmp_path, scene)
    text = str(error.value)
    assert re.search(rf"animated\.json:\d+: {re.escape(message)}", text), text
    assert "\n" not in text
