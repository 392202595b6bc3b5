"""Built-in scenes: contents as specified, deterministic, and framed so the effect is in view."""

from __future__ import annotations

import numpy as np
import pytest

from specpoly.scene import BUILTIN_SCENES, SceneError, load_scene


@pytest.fixture(scope="module")
def scenes():
    return {name: load_scene(name) for name in BUILTIN_SCENES}


def project(camera, points):
    """Pixel coordinates of world points in the pinhole camera, and their depth."""
    o, t, up = (np.asarray(v, dtype=float) for v in (camera.origin, camera.target, camera.up))
    forward = (t - o) / np.linalg.norm(t - o)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    d = np.atleast_2d(points) - o
    depth = d @ forward
    half = np.tan(np.radians(camera.fov) / 2)
    px = (d @ right / depth / half + 1) * camera.width / 2
    py = (d @ down / depth / half) * camera.width / 2 + camera.height / 2
    return px, py, depth


def in_view(camera, points):
    px, py, depth = project(camera, points)
    return (depth > 0) & (px >= 0) & (px < camera.width) & (py >= 0) & (py < camera.height)


def blocked(scene, origin, points, skip_material="floor"):
    """Whether segments from origin to the points hit a triangle (other than the floor)."""
    out = np.zeros(len(points), dtype=bool)
    for mesh in scene.meshes:
        if mesh.material == skip_material:
            continue
        p = mesh.positions[mesh.triangles]
        e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        for i, q in enumerate(points):
            d = q - origin
            h = np.cross(d, e2)
            a = (e1 * h).sum(1)
            ok = np.abs(a) > 1e-14
            s = origin - p[:, 0]
            u = (s * h).sum(1) / np.where(ok, a, 1)
            qv = np.cross(s, e1)
            v = (qv @ d) / np.where(ok, a, 1)
            t = (e2 * qv).sum(1) / np.where(ok, a, 1)
            out[i] |= np.any(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9) & (t < 1 - 1e-9))
    return out


def test_every_builtin_loads_and_flattens(scenes):
    for name, scene in scenes.items():
        flat = scene.to_runtime()
        assert scene.name == name
        assert flat["triangles"].dtype == np.int32 and flat["positions"].dtype == np.float64
        assert len(flat["material_of"]) == len(flat["triangles"]) == scene.triangle_count()
        assert scene.camera.problem() is None
        assert scene.lights and scene.warnings == [] and scene.skipped_triangles == 0
        for mesh in scene.meshes:
            np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)
            p = mesh.positions[mesh.triangles]
            g = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
            assert np.all((g * mesh.normals[mesh.triangles].sum(1)).sum(1) > 0), name


def test_builtins_are_deterministic():
    for name in BUILTIN_SCENES:
        a, b = load_scene(name).to_runtime(), load_scene(name).to_runtime()
        for key in ("positions", "normals", "triangles", "material_of"):
            np.testing.assert_array_equal(a[key], b[key])
        assert a["materials"] == b["materials"] and a["lights"] == b["lights"]


def test_chains_and_resolutions(scenes):
    expected = {
        "pool": (["T"], 1, 512),
        "ring": (["R", "RR"], 2, 64),
        "slab": (["TT"], 2, 64),
        "glints": (["R"], 1, 256),
    }
    for name, (chains, length, size) in expected.items():
        scene = scenes[name]
        assert scene.to_runtime()["chains"] == chains
        assert scene.max_chain_length == length
        assert (scene.camera.width, scene.camera.height) == (size, size)


def test_pool(scenes):
    scene = scenes["pool"]
    water = next(m for m in scene.meshes if scene.materials[m.material].type == "dielectric")
    assert len(water.triangles) >= 20_000
    assert scene.materials[water.material].int_ior == 1.33
    assert np.all(water.normals[:, 2] > 0)  # outside (air) is up
    floor = next(m for m in scene.meshes if m.material == "floor")
    assert floor.positions[:, 2].max() < water.positions[:, 2].min() - 0.5
    assert scene.lights[0].position[2] > water.positions[:, 2].max() + 1
    assert scene.camera.origin[2] > scene.camera.target[2]
    # The floor under the water (where the caustic falls) is in view.
    under = np.array([[x, y, -0.8] for x in (-0.9, 0, 0.9) for y in (-0.9, 0, 0.9)])
    assert np.all(in_view(scene.camera, under))


def test_ring(scenes):
    scene = scenes["ring"]
    wall = next(m for m in scene.meshes if scene.materials[m.material].type == "conductor")
    assert 48 <= len(wall.triangles) <= 512
    r = np.linalg.norm(wall.positions[:, :2], axis=1)
    np.testing.assert_allclose(r, 1.0)
    light = np.array(scene.lights[0].position)
    assert np.linalg.norm(light[:2]) > 2 and light[2] > wall.positions[:, 2].max()
    # Light from +x reflected by the far inner wall (x < 0) gathers in a cusp near x = -r/2
    # (the nephroid of parallel light); that floor region is visible past the wall.
    cusp = np.array([[x, y, 0.0] for x in (-0.6, -0.4, -0.2) for y in (-0.2, 0.0, 0.2)])
    assert np.all(in_view(scene.camera, cusp))
    assert not np.any(blocked(scene, np.array(scene.camera.origin), cusp))


def test_slab(scenes):
    scene = scenes["slab"]
    glass = [m for m in scene.meshes if scene.materials[m.material].type == "dielectric"]
    assert len(glass) == 2 and scene.materials[glass[0].material].int_ior == 1.5
    top, bottom = sorted(glass, key=lambda m: -m.positions[:, 2].mean())
    assert np.all(top.normals[:, 2] > 0) and np.all(bottom.normals[:, 2] < 0)
    assert top.positions[:, 2].min() > bottom.positions[:, 2].max()
    assert len(top.triangles) == len(bottom.triangles) == 512
    under = np.array([[x, y, -0.6] for x in (-0.9, 0, 0.9) for y in (-0.9, 0, 0.9)])
    assert np.all(in_view(scene.camera, under))


def test_glints(scenes):
    scene = scenes["glints"]
    plate = next(m for m in scene.meshes if scene.materials[m.material].type == "conductor")
    assert len(plate.triangles) >= 40_000
    tilt = np.degrees(np.arccos(plate.normals[:, 2]))
    assert 3 < tilt.mean() < 20
    # A glint is a triangle whose vertex normals span the half vector between light and camera
    # (an R path exists there). Count them independently of the renderer.
    centres = plate.positions[plate.triangles].mean(1)
    to_light = np.asarray(scene.lights[0].position) - centres
    to_camera = np.asarray(scene.camera.origin) - centres
    half = to_light / np.linalg.norm(to_light, axis=1, keepdims=True)
    half += to_camera / np.linalg.norm(to_camera, axis=1, keepdims=True)
    n = plate.normals[plate.triangles]
    weights = np.linalg.solve(np.transpose(n, (0, 2, 1)), half[:, :, None])[:, :, 0]
    glints = np.all(weights > 0, axis=1)
    assert glints.sum() > 300
    assert in_view(scene.camera, centres[glints]).mean() > 0.95


def test_unknown_names_are_errors():
    with pytest.raises(SceneError, match=r"^poool: not a built-in scene \(pool, ring, slab"):
        load_scene("poool")


def test_resolution_override_keeps_the_builtin(scenes):
    small = scenes["pool"].with_resolution(64, 64)
    assert (small.camera.width, small.camera.height) == (64, 64)
    assert scenes["pool"].camera.width == 512
