"""The photon-map reference (no solver, no hierarchy, no geometry term) against the deterministic
renderer on flat water, where both must agree with the closed form."""

from conftest import grid
from specpoly.reference import region_errors
from specpoly.render import make_renderer
from specpoly.scene.model import Camera, Material, PointLight, Scene


def test_photon_reference_agrees_with_the_deterministic_caustic():
    scene = Scene(
        meshes=[grid(0.0, 3.0, 8, True, "water"), grid(-0.7, 3.0, 2, True, "floor")],
        materials={
            "water": Material("water", "dielectric", int_ior=1.33),
            "floor": Material("floor", "diffuse"),
        },
        lights=[PointLight((0.0, 0.0, 1.0), (10.0,) * 3)],
        camera=Camera((0.4, 0.1, 1.5), (0, 0, -0.7), (0, 1, 0), 50.0, 24, 24),
        name="water",
    )
    renderer, _ = make_renderer(scene, "water", direct_light=False)
    deterministic = renderer.render(threads=2)["image"]
    reference = renderer.render_reference(photons=4_000_000, radius=0.08, threads=2)
    assert reference["photons_stored"] > 1_000_000
    errors, _ = region_errors(deterministic, reference["image"], 8, 0.05)
    assert len(errors) == 9
    # Photon noise and the kernel's blur of a smooth caustic: a few per cent per region at most.
    assert errors.max() < 0.03, errors
    assert abs(reference["image"].sum() / deterministic.sum() - 1) < 0.01
