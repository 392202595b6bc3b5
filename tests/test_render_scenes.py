"""Scene-level guarantees of the renderer on the built-in scenes (coarse versions where brute
force must run): pruning is conservative, path counts survive rigid and scaling transforms, and
renders survive interruption."""

import dataclasses
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from specpoly import runtime
from specpoly.render import render
from specpoly.scene import builtin, load_scene, shapes, transform


def coarse(name):
    """The built-in scene with its specular meshes re-tessellated small enough for brute force."""
    scene = load_scene(name)
    if name == "pool":
        waves = [shapes.Wave(0.05, 0.9, (1.0, 0.3), 0.0), shapes.Wave(0.03, 0.6, (-0.4, 1.0), 1.3)]
        meshes = [shapes.heightfield(8, waves).with_material("water"), scene.meshes[1]]
    elif name == "ring":
        wall = shapes.cylinder(12, 1).transformed(transform.scale([1.0, 1.0, 0.5]))
        meshes = [wall.with_material("mirror"), scene.meshes[1]]
    elif name == "slab":
        top = shapes.heightfield(2, [shapes.Wave(0.05, 0.8, (1.0, 0.4), 0.5)])
        bottom = shapes.heightfield(2, [shapes.Wave(0.04, 0.9, (0.6, -1.0), 2.0)])
        meshes = [
            top.transformed(transform.translate([0, 0, 0.25])).with_material("glass"),
            bottom.flipped().with_material("glass"),
            scene.meshes[2],
        ]
    else:
        plate = shapes.heightfield(10, bumps=[shapes.Bumps(40, 0.05, 0.08, seed=3)])
        meshes = [plate.with_material("metal"), scene.meshes[1]]
    size = {"ring": 8, "slab": 4}.get(name, 16)  # two-vertex chains cost most by brute force
    return dataclasses.replace(scene, meshes=meshes).with_resolution(size, size)


def counts(result):
    s = result.stats
    return {
        **{f"caustic {k}": v["paths_valid"] for k, v in s["caustics"].items()},
        **{f"glint {k}": v["paths_valid"] for k, v in s["glints"].items()},
    }


@pytest.mark.parametrize("name", builtin.BUILTIN_SCENES)
def test_pruning_finds_exactly_the_paths_of_brute_force(name):
    scene = coarse(name)
    data = scene.to_runtime()
    native = runtime.load()
    images, stats = [], []
    for prune in (True, False):
        r = native.Renderer(data, dielectric_reflection=scene.dielectric_reflection, prune=prune)
        out = r.render(threads=2)
        images.append(out["image"])
        stats.append(out["stats"])
    for kind in ("caustics", "glints"):
        for chain, pruned in stats[0][kind].items():
            brute = stats[1][kind][chain]
            assert pruned["paths_valid"] == brute["paths_valid"], (name, kind, chain)
            assert brute["tuples_solved"] >= pruned["tuples_solved"]
    found = [v["paths_valid"] for kind in ("caustics", "glints") for v in stats[1][kind].values()]
    assert sum(found) > 0, name
    # Splats add up in tuple order, which differs: equal up to float rounding.
    np.testing.assert_allclose(images[0], images[1], rtol=1e-6, atol=0)


TRANSFORMS = {
    "translate 1e3": transform.translate([1e3, -1e3, 1e3]),
    "scale 1e-3": transform.scale(1e-3),
    "scale 1e3": transform.scale(1e3),
    "rotate and translate": transform.compose(
        [transform.rotate([1, 2, 3], 37.0), transform.translate([5.0, -2.0, 1.0])]
    ),
}


@pytest.mark.parametrize("name", ["pool", "ring", "slab", "glints"])
def test_path_counts_are_stable_under_rigid_and_scaling_transforms(name):
    size = {"ring": 12, "slab": 8}.get(name, 24)  # two-vertex chains cost most
    scene = load_scene(name).with_resolution(size, size)
    base = render(scene, name, threads=2)
    assert sum(counts(base).values()) > 0
    for label, m in TRANSFORMS.items():
        moved = render(scene.transformed(m), name, threads=2)
        assert counts(moved) == counts(base), (name, label)
        # Intensities are rescaled with the scene, so the image itself is unchanged.
        lit = base.image > 1e-3 * base.image.max()
        rel = np.abs(moved.image[lit] / base.image[lit] - 1)
        assert np.median(rel) < 1e-3, (name, label)


def test_interrupted_render_still_writes_what_it_has(tmp_path):
    prefix = tmp_path / "pool"
    command = [sys.executable, "-m", "specpoly", "render", "pool", "-o", str(prefix)]
    command += ["--width", "1536", "--height", "1536", "--threads", "1"]
    # A child inherits an ignored SIGINT (make test started in the background of a script runs
    # with it ignored), and Python then installs no handler: the child gets the default here.
    inherited = signal.getsignal(signal.SIGINT)
    if inherited == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    finally:
        signal.signal(signal.SIGINT, inherited)
    time.sleep(4.0)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr.decode()
    stats = json.loads((tmp_path / "pool.json").read_text())
    assert stats["interrupted"] is True
    assert 0 < stats["pixels"] < 1536 * 1536
    assert (tmp_path / "pool.exr").stat().st_size > 0
    assert (tmp_path / "pool.png").stat().st_size > 0
