"""Rendered images against closed-form irradiance: a planar mirror and a flat water surface.

The expected values come from formulas in this file (mirror image of the light; Snell's law in
cylindrical coordinates) and an independent pinhole model, not from the renderer's code.
"""

import numpy as np
import pytest

from conftest import grid
from specpoly import runtime
from specpoly.render import render
from specpoly.scene.model import Camera, Material, PointLight, Scene

pytestmark = pytest.mark.skipif(
    not hasattr(runtime.load(), "Renderer"), reason="runtime built without the renderer"
)

TOLERANCE = 0.01  # the bound; the renderer is exact to ~1e-7 here


def pixel_rays(camera: Camera) -> np.ndarray:
    """Unit directions through pixel centres, (H, W, 3), horizontal fov, y down."""
    origin, target = np.array(camera.origin), np.array(camera.target)
    forward = (target - origin) / np.linalg.norm(target - origin)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan_x = np.tan(np.radians(camera.fov) / 2)
    tan_y = tan_x * camera.height / camera.width
    sx = (2 * (np.arange(camera.width) + 0.5) / camera.width - 1) * tan_x
    sy = (1 - 2 * (np.arange(camera.height) + 0.5) / camera.height) * tan_y
    d = forward + sx[None, :, None] * right + sy[:, None, None] * up
    return d / np.linalg.norm(d, axis=2, keepdims=True)


def fresnel(cos_i: np.ndarray, eta: float) -> np.ndarray:
    cos_t = np.sqrt(1 - (1 - cos_i**2) / eta**2)
    rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    return 0.5 * (rs**2 + rp**2)


def test_planar_mirror_irradiance_is_that_of_the_mirrored_light():
    # Mirror z = 0 facing up, diffuse ceiling z = h facing down, light in between.
    h, light, intensity, reflectance, albedo = 2.0, np.array([0.3, 0.2, 1.0]), 10.0, 0.9, 0.5
    camera = Camera((0, 0, 0.5), (0, 0, 2), (0, 1, 0), 60.0, 32, 32)
    scene = Scene(
        meshes=[grid(0.0, 3.0, 3, True, "mirror"), grid(h, 3.0, 2, False, "ceiling")],
        materials={
            "mirror": Material("mirror", "conductor", specular=(reflectance,) * 3),
            "ceiling": Material("ceiling", "diffuse", albedo=(albedo,) * 3),
        },
        lights=[PointLight(tuple(light), (intensity,) * 3)],
        camera=camera,
        name="mirror",
    )
    result = render(scene, "mirror", threads=2)
    d = pixel_rays(camera)
    x = np.array(camera.origin) + d * ((h - camera.origin[2]) / d[..., 2])[..., None]
    n = np.array([0.0, 0.0, -1.0])

    def irradiance(source: np.ndarray) -> np.ndarray:
        v = source - x
        dist = np.linalg.norm(v, axis=2)
        return intensity * (v @ n) / dist / dist**2

    mirrored = light * np.array([1, 1, -1])  # d is the mirrored distance
    expected = albedo / np.pi * (irradiance(light) + reflectance * irradiance(mirrored))
    error = np.abs(result.image[..., 1] / expected - 1)
    assert error.max() <= TOLERANCE, error.max()
    assert result.stats["caustics"]["R"]["paths_valid"] == camera.width * camera.height


def test_flat_water_irradiance_follows_snell_in_closed_form():
    eta, h1, h2, intensity, albedo = 1.33, 1.0, 0.7, 10.0, 0.5
    camera = Camera((0.4, 0.1, 1.5), (0, 0, -h2), (0, 1, 0), 50.0, 24, 24)
    scene = Scene(
        meshes=[grid(0.0, 3.0, 8, True, "water"), grid(-h2, 3.0, 2, True, "floor")],
        materials={
            "water": Material("water", "dielectric", int_ior=eta, ext_ior=1.0),
            "floor": Material("floor", "diffuse", albedo=(albedo,) * 3),
        },
        lights=[PointLight((0.0, 0.0, h1), (intensity,) * 3)],
        camera=camera,
        name="water",
    )
    result = render(scene, "water", threads=2)
    d = pixel_rays(camera)
    origin = np.array(camera.origin)
    at_surface = origin + d * (-origin[2] / d[..., 2])[..., None]
    cos_c = -d[..., 2]
    sin_t = np.sqrt(1 - cos_c**2) / eta
    horizontal = d[..., :2] / np.linalg.norm(d[..., :2], axis=2, keepdims=True)
    down = np.concatenate([horizontal * sin_t[..., None], -np.sqrt(1 - sin_t**2)[..., None]], 2)
    floor = at_surface + down * (h2 / np.sqrt(1 - sin_t**2))[..., None]
    rho = np.linalg.norm(floor[..., :2], axis=2)

    # Irradiance at radius rho from the light's axis: E = I T sin(t1) / (rho d rho / d t1), with
    # rho(t1) = h1 tan t1 + h2 tan t2 and sin t1 = eta sin t2, t1 found by bisection.
    lo, hi = np.full(rho.shape, 1e-9), np.full(rho.shape, np.pi / 2 - 1e-9)
    for _ in range(100):
        mid = (lo + hi) / 2
        t2 = np.arcsin(np.sin(mid) / eta)
        below = h1 * np.tan(mid) + h2 * np.tan(t2) < rho
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    t1 = (lo + hi) / 2
    t2 = np.arcsin(np.sin(t1) / eta)
    drho = h1 / np.cos(t1) ** 2 + h2 / np.cos(t2) ** 2 * np.cos(t1) / (eta * np.cos(t2))
    irradiance = intensity * (1 - fresnel(np.cos(t1), eta)) * np.sin(t1) / (rho * drho)
    # The camera sees the floor through the surface: transmittance and the n^2 radiance law.
    seen = (1 - fresnel(cos_c, eta)) / eta**2
    expected = seen * albedo / np.pi * irradiance
    error = np.abs(result.image[..., 0] / expected - 1)
    assert error.max() <= TOLERANCE, error.max()
