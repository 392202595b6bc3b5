"""The native JSON scene format: a full scene, the flattened runtime dict, and bad input."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from specpoly.scene import SceneError, load_scene
from specpoly.scene.ior import CONDUCTORS, DIELECTRICS

SCENE = {
    "camera": {
        "origin": [0, -4, 3],
        "target": [0, 0, 0],
        "up": [0, 0, 1],
        "fov": 50,
        "width": 64,
        "height": 48,
    },
    "lights": [
        {"type": "point", "position": [1, 2, 5], "intensity": [10, 20, 30]},
        {"position": [0, 0, 4], "intensity": 5},
    ],
    "materials": {
        "floor": {"type": "diffuse", "albedo": [0.2, 0.4, 0.6]},
        "mirror": {"type": "conductor"},
        "gold": {"type": "conductor", "material": "Au"},
        "custom": {"type": "conductor", "eta": [0.2, 0.3, 0.4], "k": 3.0},
        "water": {"type": "dielectric", "int_ior": "water", "ext_ior": 1.0},
        "unused": {"type": "diffuse"},
    },
    "shapes": [
        {
            "type": "rectangle",
            "material": "floor",
            "transform": [{"scale": 3}, {"translate": [0, 0, -1]}],
        },
        {
            "type": "sphere",
            "material": "mirror",
            "center": [1, 0, 0],
            "radius": 0.5,
            "segments": 8,
            "rings": 4,
        },
        {
            "type": "cylinder",
            "material": "gold",
            "segments": 6,
            "flip_normals": True,
            "transform": [{"rotate": {"axis": [1, 0, 0], "angle": 90}}],
        },
        {
            "type": "disk",
            "material": "custom",
            "segments": 5,
            "transform": [{"lookat": {"origin": [0, 0, 2], "target": [0, 0, 0], "up": [0, 1, 0]}}],
        },
        {
            "type": "heightfield",
            "material": "water",
            "resolution": 4,
            "waves": [{"amplitude": 0.01, "wavelength": 0.5, "direction": [1, 1], "phase": 0.5}],
            "bumps": {"count": 3, "amplitude": 0.01, "radius": 0.2, "seed": 2},
            "transform": [{"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1]}],
        },
    ],
    "integrator": {"max_chain_length": 2, "dielectric_reflection": False},
}


def write(tmp_path, scene, name="scene.json"):
    path = tmp_path / name
    path.write_text(json.dumps(scene, indent=2))
    return path


def test_full_scene_flattens_for_the_runtime(tmp_path):
    scene = load_scene(str(write(tmp_path, SCENE)))
    flat = scene.to_runtime()
    assert set(flat) == {
        "positions",
        "normals",
        "triangles",
        "material_of",
        "materials",
        "lights",
        "camera",
        "chains",
    }
    v, f = len(flat["positions"]), len(flat["triangles"])
    assert flat["positions"].shape == (v, 3) and flat["positions"].dtype == np.float64
    assert flat["normals"].shape == (v, 3) and flat["normals"].dtype == np.float64
    assert flat["triangles"].shape == (f, 3) and flat["triangles"].dtype == np.int32
    assert flat["material_of"].shape == (f,) and flat["material_of"].dtype == np.int32
    assert flat["triangles"].max() == v - 1
    # Used materials only, in order of first use; the unused one is dropped.
    names = [m["name"] for m in flat["materials"]]
    assert names == ["floor", "mirror", "gold", "custom", "water"]
    counts = np.bincount(flat["material_of"])
    assert list(counts) == [2, 2 * 8 + 2 * 8 * (4 - 2), 2 * 6, 5, 2 * 16]
    gold = flat["materials"][2]
    assert gold == {
        "name": "gold",
        "type": "conductor",
        "albedo": [0.5, 0.5, 0.5],
        "specular": [1.0, 1.0, 1.0],
        "complex_ior": True,
        "eta": list(CONDUCTORS["Au"][0]),
        "k": list(CONDUCTORS["Au"][1]),
        "int_ior": 1.5,
        "ext_ior": 1.0,
    }
    assert flat["materials"][1]["complex_ior"] is False
    assert flat["materials"][3]["k"] == [3.0, 3.0, 3.0]
    assert flat["materials"][4]["int_ior"] == DIELECTRICS["water"]
    assert flat["materials"][0]["albedo"] == [0.2, 0.4, 0.6]
    assert flat["lights"] == [
        {"position": [1.0, 2.0, 5.0], "intensity": [10.0, 20.0, 30.0]},
        {"position": [0.0, 0.0, 4.0], "intensity": [5.0, 5.0, 5.0]},
    ]
    assert flat["camera"] == {
        "origin": [0.0, -4.0, 3.0],
        "target": [0.0, 0.0, 0.0],
        "up": [0.0, 0.0, 1.0],
        "fov": 50.0,
        "width": 64,
        "height": 48,
    }
    assert flat["chains"] == ["R", "T", "RR", "RT", "TR", "TT"]  # conductors + dielectric

    # Placement, against points worked out by hand.
    floor = scene.meshes[0]
    assert floor.positions[:, 2].tolist() == [-1.0] * 4
    assert np.abs(floor.positions[:, :2]).max() == 3.0
    ball = scene.meshes[1]
    np.testing.assert_allclose(np.linalg.norm(ball.positions - [1, 0, 0], axis=1), 0.5)
    tube = scene.meshes[2]  # rotated +90 about x: local z goes to -y; flipped: normals inward
    assert tube.positions[:, 1].min() == pytest.approx(-1.0) and tube.positions[:, 1].max() <= 0
    radial = tube.positions * [1, 0, 1]
    assert np.all((tube.normals * radial).sum(1) < 0)
    disk = scene.meshes[3]  # looking from z = 2 at the origin: the normal faces down
    np.testing.assert_allclose(disk.normals, [[0, 0, -1]] * len(disk.normals), atol=1e-15)
    assert np.all(disk.positions[:, 2] == 2)
    water = scene.meshes[4]
    assert abs(water.positions[:, 2] - 0.5).max() < 0.03
    assert np.all(water.normals[:, 2] > 0.9)


def test_mesh_files_are_relative_to_the_scene(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tri.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n"
    )
    scene = copy.deepcopy(SCENE)
    scene["shapes"] = [
        {
            "type": "obj",
            "file": "meshes/tri.obj",
            "material": "floor",
            "transform": [{"translate": [0, 0, 1]}],
        }
    ]
    loaded = load_scene(str(write(tmp_path, scene)))
    assert loaded.skipped_triangles == 1
    assert any("1 zero-area triangles skipped" in w for w in loaded.warnings)
    np.testing.assert_allclose(loaded.meshes[0].positions[:, 2], 1.0)
    np.testing.assert_allclose(loaded.meshes[0].normals, [[0, 0, 1]] * 3)


def test_explicit_chains_and_their_default_length(tmp_path):
    scene = copy.deepcopy(SCENE)
    scene["integrator"] = {"chains": ["TT", "R"]}
    loaded = load_scene(str(write(tmp_path, scene)))
    assert loaded.max_chain_length == 2
    assert loaded.to_runtime()["chains"] == ["TT", "R"]


def test_resolution_override(tmp_path):
    scene = load_scene(str(write(tmp_path, SCENE))).with_resolution(32, 16)
    assert scene.to_runtime()["camera"]["width"] == 32
    assert scene.camera.height == 16


def line_of(text, needle):
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def edited(path_and_value):
    """A copy of SCENE with one field set (a path of keys and indices, then the value)."""
    scene = copy.deepcopy(SCENE)
    *keys, value = path_and_value
    node = scene
    for key in keys[:-1]:
        node = node[key]
    if value is DELETE:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return scene


DELETE = object()

BAD = [
    # (edit, expected message after "scene.json:LINE: ", text on the expected line)
    (("shapes", 1, "material", "glas"), "shapes[1].material: unknown material 'glas'", '"glas"'),
    (("shapes", 1, "type", "cube"), "shapes[1].type: unknown value 'cube'", '"cube"'),
    (("shapes", 0, "colour", 1), "shapes[0].colour: unknown key", '"colour"'),
    (("camera", "fov", 0), "camera.fov: must be in (0, 180) degrees", '"fov"'),
    (("camera", "fov", 180), "camera.fov: must be in (0, 180) degrees", '"fov"'),
    (("camera", "width", 0), "camera.width: must be a positive number of pixels", '"width"'),
    (("camera", "height", -5), "camera.height: must be a positive", '"height"'),
    (("camera", "width", 6.5), "camera.width: expected an integer", '"width"'),
    (("camera", "up", [0, 4, -3]), "camera.up: is parallel to the viewing direction", '"up"'),
    (("camera", "target", [0, -4, 3]), "camera.target: is the same point as origin", '"target"'),
    (("camera", "origin", [0, "a", 1]), "camera.origin[1]: expected a number", '"a"'),
    (("camera", "origin", [0, 1]), "camera.origin: expected an array of 3 numbers", '"origin"'),
    (("lights", 0, "type", "spot"), "lights[0].type: unknown value 'spot'", '"spot"'),
    (("lights", 1, "intensity", -1), "lights[1].intensity: must be >= 0", '"intensity": -1'),
    (("lights", []), "lights: expected at least 1 element", '"lights"'),
    (("materials", "water", "int_ior", 0), "materials.water.int_ior: must be > 0", '"int_ior"'),
    (
        ("materials", "water", "int_ior", "glas"),
        "materials.water.int_ior: unknown material",
        '"glas"',
    ),
    (("materials", "custom", "eta", [1, -1, 1]), "materials.custom.eta[1]: an index of", "-1"),
    (
        ("materials", "custom", "k", DELETE),
        "materials.custom: a conductor needs both eta and k",
        '"custom"',
    ),
    (
        ("materials", "gold", "material", "Pt"),
        "materials.gold.material: unknown conductor 'Pt'",
        '"Pt"',
    ),
    (
        ("materials", "floor", "albedo", 1.5),
        "materials.floor.albedo: an albedo above 1",
        '"albedo"',
    ),
    (
        ("materials", "floor", "type", "plastic"),
        "materials.floor.type: unknown value 'plastic'",
        '"plastic"',
    ),
    (
        ("shapes", 0, "transform", 0, {"translate": [1, 2]}),
        "shapes[0].transform[0].translate: expected an array of 3 numbers",
        '"translate"',
    ),
    (
        ("shapes", 0, "transform", 1, {"translate": [1, 2, 3], "scale": 2}),
        "shapes[0].transform[1]: each transform step has exactly one",
        "{",
    ),
    (
        ("shapes", 0, "transform", 0, {"scale": 0}),
        "shapes[0].transform[0].scale: a zero scale",
        '"scale"',
    ),
    (
        ("shapes", 0, "transform", 0, {"shear": 1}),
        "shapes[0].transform[0].shear: unknown key",
        '"shear"',
    ),
    (
        ("shapes", 2, "transform", 0, "rotate", {"axis": [0, 0, 0], "angle": 1}),
        "shapes[2].transform[0].rotate: the rotation axis is zero",
        '"rotate"',
    ),
    (
        ("shapes", 4, "transform", 0, {"matrix": [1, 2, 3]}),
        "shapes[4].transform[0].matrix: expected 16 numbers",
        '"matrix"',
    ),
    (
        ("shapes", 3, "transform", 0, "lookat", "up", [0, 0, 1]),
        "shapes[3].transform[0].lookat: up is parallel",
        '"lookat"',
    ),
    (("shapes", 1, "segments", 2), "shapes[1].segments: must be >= 3", '"segments"'),
    (("shapes", 1, "radius", -1), "shapes[1].radius: must be > 0", '"radius"'),
    (("shapes", 4, "resolution", 100000), "shapes[4].resolution: must be <= 4096", '"resolution"'),
    (
        ("shapes", 4, "waves", 0, "wavelength", 0),
        "shapes[4].waves[0].wavelength: must be > 0",
        '"wavelength"',
    ),
    (
        ("shapes", 2, "flip_normals", "yes"),
        "shapes[2].flip_normals: expected true or false",
        '"flip_normals"',
    ),
    (("shapes", 0, "file", "a.obj"), "shapes[0].file: unknown key", '"file"'),
    (
        ("integrator", "max_chain_length", 0),
        "integrator.max_chain_length: must be >= 1",
        '"max_chain_length"',
    ),
    (
        ("integrator", "chains", ["R", "RX"]),
        "integrator.chains[1]: 'RX': unknown letter 'X'",
        '"RX"',
    ),
    (("integrator", "chains", ["RRR"]), "integrator.chains[0]: 'RRR' is longer than", '"RRR"'),
    (("integrator", "chains", ["R", "R"]), "integrator.chains[1]: 'R' is listed twice", '"R"'),
    (("integrator", "bounces", 3), "integrator.bounces: unknown key", '"bounces"'),
]


@pytest.mark.parametrize(("edit", "message", "marker"), BAD, ids=[b[1][:50] for b in BAD])
def test_bad_fields_name_file_line_and_field(tmp_path, edit, message, marker):
    scene = edited(edit)
    path = write(tmp_path, scene)
    with pytest.raises(SceneError) as error:
        load_scene(str(path))
    text = str(error.value)
    prefix, _, rest = text.partition(": ")
    assert prefix.startswith(str(path) + ":"), text
    line = int(prefix.rsplit(":", 1)[1])
    assert rest.startswith(message), text
    assert marker in path.read_text().splitlines()[line - 1], (text, marker)
    assert "\n" not in text


def test_non_finite_numbers_are_named(tmp_path):
    for edit, message in [
        (("camera", "fov", math.nan), "camera.fov: must be finite, got nan"),
        (("lights", 0, "position", 1, math.inf), "lights[0].position[1]: must be finite"),
        (
            ("shapes", 0, "transform", 1, "translate", 2, -math.inf),
            "shapes[0].transform[1].translate[2]: must be finite",
        ),
        (("materials", "water", "int_ior", math.inf), "materials.water.int_ior: must be finite"),
    ]:
        path = write(tmp_path, edited(edit))  # json.dumps writes NaN and Infinity
        with pytest.raises(SceneError) as error:
            load_scene(str(path))
        text = str(error.value)
        line = int(text.split(": ")[0].rsplit(":", 1)[1])
        assert text.split(": ", 1)[1].startswith(message), text
        assert (
            "NaN" in path.read_text().splitlines()[line - 1]
            or "Infinity" in (path.read_text().splitlines()[line - 1])
        )
    path.write_text(json.dumps(SCENE).replace('"fov": 50', '"fov": 1e999'))
    with pytest.raises(SceneError, match=r"json:1: camera\.fov: must be finite, got inf"):
        load_scene(str(path))


def test_malformed_json_names_the_line(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{\n  "camera": {\n    "origin": [0, 0, 1],,\n  }\n}\n')
    with pytest.raises(
        SceneError,
        match=r"broken\.json:3: Expecting property name enclosed in double quotes \(column 25\)",
    ):
        load_scene(str(path))
    path.write_text('{\n  "camera": {},\n  "camera": {}\n}\n')
    with pytest.raises(SceneError, match=r"broken\.json:3: duplicate key 'camera'"):
        load_scene(str(path))
    path.write_bytes(b"\xff\xfe{")
    with pytest.raises(SceneError, match=r"broken\.json: cannot read the file"):
        load_scene(str(path))


def test_missing_fields_and_files(tmp_path):
    scene = copy.deepcopy(SCENE)
    del scene["camera"]
    with pytest.raises(SceneError, match=r"scene\.json:1: missing required key 'camera'"):
        load_scene(str(write(tmp_path, scene)))
    scene = copy.deepcopy(SCENE)
    del scene["shapes"][1]["material"]
    with pytest.raises(SceneError, match=r"shapes\[1\]: missing required key 'material'"):
        load_scene(str(write(tmp_path, scene)))
    scene = copy.deepcopy(SCENE)
    scene["shapes"][0] = {"type": "ply", "file": "nowhere.ply", "material": "floor"}
    path = write(tmp_path, scene)
    with pytest.raises(SceneError) as error:
        load_scene(str(path))
    assert f"shapes[0].file: no such file '{tmp_path / 'nowhere.ply'}'" in str(error.value)
    with pytest.raises(SceneError, match=r"^gone\.json: no such file$"):
        load_scene("gone.json")
    with pytest.raises(SceneError, match=r"^scene\.txt: not a built-in scene"):
        load_scene("scene.txt")


def test_mesh_errors_name_the_mesh_file(tmp_path):
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n")
    scene = copy.deepcopy(SCENE)
    scene["shapes"] = [{"type": "obj", "file": "bad.obj", "material": "floor"}]
    with pytest.raises(SceneError) as error:
        load_scene(str(write(tmp_path, scene)))
    assert str(error.value).startswith(f"{tmp_path / 'bad.obj'}:4: zero vertex normal")


def test_dielectric_defaults_and_named_iors(tmp_path):
    scene = copy.deepcopy(SCENE)
    scene["materials"]["water"] = {"type": "dielectric"}
    scene["materials"]["glass"] = {"type": "dielectric", "int_ior": "bk7", "ext_ior": "water"}
    scene["shapes"].append({"type": "rectangle", "material": "glass"})
    loaded = load_scene(str(write(tmp_path, scene)))
    assert (loaded.materials["water"].int_ior, loaded.materials["water"].ext_ior) == (1.5, 1.0)
    assert loaded.materials["glass"].int_ior == pytest.approx(1.5046)
    assert loaded.materials["glass"].ext_ior == pytest.approx(1.333)
    assert math.isclose(loaded.camera.fov, 50)
