"""The renderer's own checks of what it is handed: each bad field gives a one-line ValueError
naming it (the scene loader catches most of these first; the binding must not crash either)."""

import numpy as np
import pytest

from conftest import run_cli
from specpoly import runtime
from specpoly.scene import load_scene


def flat():
    return load_scene("pool").with_resolution(8, 8).to_runtime()


def bad_positions(d):
    d["positions"][0, 0] = np.nan


def bad_index(d):
    d["triangles"][0, 0] = len(d["positions"])


def bad_material_of(d):
    d["material_of"][0] = 7


def bad_shape(d):
    d["normals"] = d["normals"][:, :2]


def bad_ior(d):
    d["materials"][0]["int_ior"] = -1.0


def bad_type(d):
    d["materials"][0]["type"] = "plastic"


def bad_fov(d):
    d["camera"]["fov"] = 0.0


def bad_up(d):
    d["camera"]["up"] = [0.0, 2.6, -2.9]


def bad_chain(d):
    d["chains"] = ["TX"]


def missing_kernel(d):
    d["chains"] = ["TTTT"]


@pytest.mark.parametrize(
    "spoil, message",
    [
        (bad_positions, "positions[0]: not finite"),
        (bad_index, "triangles[0]: vertex index out of range"),
        (bad_material_of, "material_of[0]: material index out of range"),
        (bad_shape, "normals: expected an (N, 3) array"),
        (bad_ior, "materials.water: int_ior and ext_ior must be finite and > 0"),
        (bad_type, "materials.water.type: unknown material type 'plastic'"),
        (bad_fov, "camera.fov: must lie in (0, 180) degrees"),
        (bad_up, "camera.up: parallel to the view direction"),
        (bad_chain, "chains: 'TX' is not a word over R and T"),
        (missing_kernel, "chains: TTTT has no built kernel"),
    ],
)
def test_bad_runtime_scene_is_a_one_line_error(spoil, message):
    d = flat()
    spoil(d)
    with pytest.raises(ValueError) as error:
        runtime.load().Renderer(d)
    assert message in str(error.value) and "\n" not in str(error.value)


def test_bad_tile_and_reference_settings(tmp_path):
    r = runtime.load().Renderer(flat())
    with pytest.raises(ValueError, match="tile: outside the frame or empty"):
        r.render(tile=(0, 0, 9, 8))
    with pytest.raises(ValueError, match="photons: must be positive"):
        r.render_reference(photons=0)
    done = run_cli("reference", "pool", "-o", str(tmp_path / "x"), "--photons", "0")
    assert done.returncode == 2
    assert done.stderr.strip() == (
        "specpoly: error: --photons, --samples and --block: must be positive"
    )
