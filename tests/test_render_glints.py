"""Glints on a planar mirror: found exactly once through shared edges and vertices, and splatted
with the closed-form value (irradiance of the mirrored light at the pinhole over the pixel's
solid angle)."""

import numpy as np
import pytest

from conftest import grid
from specpoly.render import render
from specpoly.scene.model import Camera, Material, PointLight, Scene

INTENSITY, REFLECTANCE = 5.0, 0.8


def mirror_scene(reflection_point, cells):
    p = np.array(reflection_point, float)
    eye = p + np.array([0.3, 0.1, 1.0])
    light = p + np.array([-0.24, -0.08, 0.8])  # the mirror image of the eye's ray, scaled
    camera = Camera(tuple(eye), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 70.0, 64, 48)
    scene = Scene(
        meshes=[grid(0.0, 1.0, cells, True, "mirror")],
        materials={"mirror": Material("mirror", "conductor", specular=(REFLECTANCE,) * 3)},
        lights=[PointLight(tuple(light), (INTENSITY,) * 3)],
        camera=camera,
        name="glint",
    )
    return scene, eye, light, p


def expected_splat(camera, eye, light, p):
    mirrored = light * np.array([1, 1, -1])
    irradiance = REFLECTANCE * INTENSITY / np.sum((eye - mirrored) ** 2)
    forward = -eye / np.linalg.norm(eye)
    cos_theta = np.dot(p - eye, forward) / np.linalg.norm(p - eye)
    tan_x = np.tan(np.radians(camera.fov) / 2)
    tan_y = tan_x * camera.height / camera.width
    pixel = (2 * tan_x / camera.width) * (2 * tan_y / camera.height) * cos_theta**3
    return irradiance / pixel


@pytest.mark.parametrize(
    "where, point, cells",
    [
        ("inside a triangle", (0.1, -0.25, 0.0), 2),
        ("on the shared diagonal edge", (0.2, 0.2, 0.0), 1),
        ("on an axis-aligned shared edge", (0.0, 0.37, 0.0), 2),
        ("at a vertex shared by six triangles", (1 / 3, 1 / 3, 0.0), 3),
    ],
)
def test_glint_found_once_with_its_closed_form_value(where, point, cells):
    scene, eye, light, p = mirror_scene(point, cells)
    result = render(scene, "glint", threads=2)
    assert result.stats["glints"]["R"]["paths_valid"] == 1, where
    assert result.stats["glint_paths"] == 1, where
    lit = np.argwhere(result.image[..., 0] > 0)
    assert len(lit) == 1, where
    value = result.image[tuple(lit[0])][0]
    assert abs(value / expected_splat(scene.camera, eye, light, p) - 1) <= 0.01, where
