"""Built-in procedural scenes: nothing is downloaded, everything is seeded and deterministic.

* ``pool``: wavy water (a 100 x 100-cell heightfield, 20 000 triangles, int_ior 1.33, normals
  up) over a diffuse floor 0.8 below; a point light high above; chains T.
* ``ring``: an open mirror ring (radius 1, height 0.5, 24 segments) on a diffuse floor; a low
  point light to the side makes the cardioid-like caustic inside it; chains R and RR.
* ``slab``: a glass slab (int_ior 1.5, 16 x 16 cells per face) of two wavy faces, the top
  one's normals up and the bottom one's down, no side walls, above a diffuse floor; chains TT.
* ``glints``: a plate of aluminium with 2500 small seeded bumps (150 x 150 cells) on a dark
  floor; camera and a distant light at mirror elevations so that it sparkles; chains R.
"""

from __future__ import annotations

from collections.abc import Callable

from . import shapes, transform
from .ior import CONDUCTORS
from .model import Camera, Material, Mesh, PointLight, Scene

BUILTIN_SCENES = ("pool", "ring", "slab", "glints")


def _place(mesh: Mesh, material: str, *steps: transform.Matrix) -> Mesh:
    return mesh.transformed(transform.compose(steps)).with_material(material)


def pool() -> Scene:
    """Wavy water over a floor: refraction caustics (chain T)."""
    waves = [
        shapes.Wave(0.012, 0.55, (1.0, 0.3), 0.0),
        shapes.Wave(0.009, 0.37, (-0.4, 1.0), 1.3),
        shapes.Wave(0.007, 0.29, (0.8, -0.7), 2.1),
        shapes.Wave(0.005, 0.23, (0.2, 1.0), 4.0),
    ]
    water = shapes.heightfield(100, waves)
    floor = _place(
        shapes.rectangle(1), "floor", transform.scale(1.6), transform.translate([0, 0, -0.8])
    )
    return Scene(
        meshes=[water.with_material("water"), floor],
        materials={
            "water": Material("water", "dielectric", int_ior=1.33, ext_ior=1.0),
            "floor": Material("floor", "diffuse", albedo=(0.75, 0.8, 0.85)),
        },
        lights=[PointLight((0.3, 0.2, 3.0), (15.0, 15.0, 15.0))],
        camera=Camera((0.0, -2.6, 2.2), (0.0, 0.0, -0.7), (0.0, 0.0, 1.0), 45.0, 512, 512),
        max_chain_length=1,
        chains=["T"],
        name="pool",
    )


def ring() -> Scene:
    """A mirror ring on a floor: reflection caustics (chains R and RR)."""
    wall = _place(shapes.cylinder(24, 1), "mirror", transform.scale([1.0, 1.0, 0.5]))
    floor = _place(shapes.rectangle(1), "floor", transform.scale(2.5))
    return Scene(
        meshes=[wall, floor],
        materials={
            "mirror": Material("mirror", "conductor"),
            "floor": Material("floor", "diffuse", albedo=(0.8, 0.8, 0.8)),
        },
        lights=[PointLight((4.0, 0.0, 1.5), (40.0, 40.0, 40.0))],
        camera=Camera((1.6, -2.2, 2.6), (-0.3, 0.0, 0.0), (0.0, 0.0, 1.0), 45.0, 64, 64),
        max_chain_length=2,
        chains=["R", "RR"],
        name="ring",
    )


def slab() -> Scene:
    """A wavy glass slab over a floor: two refractions (chain TT)."""
    # 16 x 16 cells per face: the pair traversal (about 40 ms per shading point here, docs/
    # rendering.md) costs more than the few TT solves that survive it.
    top = shapes.heightfield(
        16, [shapes.Wave(0.03, 0.8, (1.0, 0.4), 0.5), shapes.Wave(0.02, 0.6, (-0.3, 1.0), 1.0)]
    )
    bottom = shapes.heightfield(
        16, [shapes.Wave(0.025, 0.9, (0.6, -1.0), 2.0), shapes.Wave(0.015, 0.7, (1.0, 0.9), 0.2)]
    )
    floor = _place(
        shapes.rectangle(1), "floor", transform.scale(1.8), transform.translate([0, 0, -0.6])
    )
    return Scene(
        meshes=[
            _place(top, "glass", transform.translate([0, 0, 0.25])),
            bottom.flipped().with_material("glass"),
            floor,
        ],
        materials={
            "glass": Material("glass", "dielectric", int_ior=1.5, ext_ior=1.0),
            "floor": Material("floor", "diffuse", albedo=(0.8, 0.78, 0.72)),
        },
        lights=[PointLight((0.2, 0.1, 2.5), (12.0, 12.0, 12.0))],
        camera=Camera((-0.1, -3.3, 2.9), (-0.15, 0.05, -0.45), (0.0, 0.0, 1.0), 45.0, 64, 64),
        max_chain_length=2,
        chains=["TT"],
        name="slab",
    )


def glints() -> Scene:
    """A bumpy metal plate seen near the light's mirror direction: glints (chain R)."""
    plate = shapes.heightfield(150, bumps=[shapes.Bumps(2500, 0.012, 0.02, seed=7)])
    floor = _place(
        shapes.rectangle(1), "floor", transform.scale(3.0), transform.translate([0, 0, -0.05])
    )
    eta, k = CONDUCTORS["Al"]
    return Scene(
        meshes=[plate.with_material("metal"), floor],
        materials={
            "metal": Material("metal", "conductor", complex_ior=True, eta=eta, k=k),
            "floor": Material("floor", "diffuse", albedo=(0.1, 0.1, 0.1)),
        },
        lights=[PointLight((0.0, 8.0, 5.1), (100.0, 100.0, 100.0))],
        camera=Camera((0.0, -2.6, 1.65), (0.0, 0.1, -0.05), (0.0, 0.0, 1.0), 45.0, 256, 256),
        max_chain_length=1,
        chains=["R"],
        name="glints",
    )


_BUILDERS: dict[str, Callable[[], Scene]] = {
    "pool": pool,
    "ring": ring,
    "slab": slab,
    "glints": glints,
}


def builtin_scene(name: str) -> Scene:
    """A fresh copy of the named built-in scene (KeyError for an unknown name)."""
    return _BUILDERS[name]()
