"""Mitsuba XML import: equivalence with the native JSON, approximations, and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import plyfile
import pytest

from specpoly.scene import SceneError, load_scene

TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\n"

XML = """\
<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <default name="res" value="64"/>
    <default name="metal" value="Au"/>
    <integrator type="specpoly">
        <integer name="max_chain_length" value="2"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="0, -4, 3" target="0, 0, 0" up="0, 0, 1"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="48"/>
        </film>
    </sensor>
    <bsdf type="twosided" id="floor">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.2, 0.4, 0.6"/>
        </bsdf>
    </bsdf>
    <bsdf type="conductor" id="mirror"/>
    <bsdf type="conductor" id="gold">
        <string name="material" value="$metal"/>
    </bsdf>
    <bsdf type="dielectric" id="water">
        <string name="int_ior" value="water"/>
        <float name="ext_ior" value="1.0"/>
    </bsdf>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3"/>
            <translate x="0" y="0" z="-1"/>
        </transform>
        <ref id="floor"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="1" y="0" z="0"/>
        <float name="radius" value="0.5"/>
        <integer name="segments" value="8"/>
        <integer name="rings" value="4"/>
        <ref id="mirror"/>
    </shape>
    <shape type="cylinder">
        <integer name="segments" value="6"/>
        <boolean name="flip_normals" value="true"/>
        <transform name="to_world">
            <rotate x="1" angle="90"/>
        </transform>
        <ref id="gold"/>
    </shape>
    <shape type="obj">
        <string name="filename" value="tri.obj"/>
        <transform name="to_world">
            <matrix value="1 0 0 0  0 1 0 0  0 0 1 0.5  0 0 0 1"/>
        </transform>
        <ref id="water"/>
    </shape>
    <shape type="ply">
        <string name="filename" value="quad.ply"/>
        <transform name="to_world">
            <rotate value="0, 0, 1" angle="45"/>
            <translate value="0 0 2"/>
        </transform>
        <ref id="floor"/>
    </shape>
    <emitter type="point">
        <point name="position" value="1, 2, 5"/>
        <rgb name="intensity" value="10, 20, 30"/>
    </emitter>
    <emitter type="point">
        <transform name="to_world">
            <translate z="4"/>
        </transform>
        <spectrum name="intensity" value="5"/>
    </emitter>
</scene>
"""

JSON = {
    "camera": {
        "origin": [0, -4, 3],
        "target": [0, 0, 0],
        "up": [0, 0, 1],
        "fov": math.degrees(2 * math.atan(math.tan(math.radians(20)) * 64 / 48)),
        "width": 64,
        "height": 48,
    },
    "lights": [
        {"position": [1, 2, 5], "intensity": [10, 20, 30]},
        {"position": [0, 0, 4], "intensity": 5},
    ],
    "materials": {
        "floor": {"type": "diffuse", "albedo": [0.2, 0.4, 0.6]},
        "mirror": {"type": "conductor"},
        "gold": {"type": "conductor", "material": "Au"},
        "water": {"type": "dielectric", "int_ior": "water", "ext_ior": 1.0},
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
            "type": "obj",
            "file": "tri.obj",
            "material": "water",
            "transform": [{"translate": [0, 0, 0.5]}],
        },
        {
            "type": "ply",
            "file": "quad.ply",
            "material": "floor",
            "transform": [{"rotate": {"axis": [0, 0, 1], "angle": 45}}, {"translate": [0, 0, 2]}],
        },
    ],
    "integrator": {"max_chain_length": 2},
}


def write_meshes(folder):
    (folder / "tri.obj").write_text(TRIANGLE_OBJ)
    vertex = np.array(
        [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")]
    )
    face = np.empty(1, dtype=[("vertex_indices", "i4", (4,))])
    face["vertex_indices"] = [[0, 1, 2, 3]]
    plyfile.PlyData(
        [plyfile.PlyElement.describe(vertex, "vertex"), plyfile.PlyElement.describe(face, "face")]
    ).write(str(folder / "quad.ply"))


def write_xml(tmp_path, text, name="scene.xml"):
    write_meshes(tmp_path)
    path = tmp_path / name
    path.write_text(text)
    return path


def test_mitsuba_and_json_give_the_same_flattened_scene(tmp_path):
    xml = load_scene(str(write_xml(tmp_path, XML))).to_runtime()
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(JSON))
    native = load_scene(str(path)).to_runtime()
    assert xml.keys() == native.keys()
    for key in ("positions", "normals"):
        np.testing.assert_allclose(xml[key], native[key], atol=1e-12)
    for key in ("triangles", "material_of"):
        np.testing.assert_array_equal(xml[key], native[key])
    assert xml["materials"] == native["materials"]
    assert xml["lights"] == native["lights"]
    for key in ("origin", "target", "up"):
        direction = np.subtract(xml["camera"]["target"], xml["camera"]["origin"])
        if key == "target":  # Mitsuba keeps only the direction: compare that
            np.testing.assert_allclose(
                direction / np.linalg.norm(direction),
                np.array([0, 4, -3]) / 5,
                atol=1e-12,
            )
        else:
            up = np.asarray(xml["camera"][key])
            expected = np.asarray(native["camera"][key], dtype=float)
            if key == "up":  # orthogonalised against the view direction, same plane
                assert np.dot(up, direction) == pytest.approx(0, abs=1e-12)
                assert np.linalg.det([up, expected, direction]) == pytest.approx(0, abs=1e-12)
                assert np.dot(up, expected) > 0
            else:
                np.testing.assert_allclose(up, expected, atol=1e-12)
    assert xml["camera"]["fov"] == pytest.approx(native["camera"]["fov"], rel=1e-12)
    assert (xml["camera"]["width"], xml["camera"]["height"]) == (64, 48)
    assert xml["chains"] == native["chains"] == ["R", "T", "RR", "RT", "TR", "TT"]


def test_area_emitter_becomes_a_point_light(tmp_path):
    text = XML.replace(
        '    <emitter type="point">\n        <point',
        """    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.5" y="0.25" z="1"/>
            <translate x="0" y="1" z="6"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="2, 4, 8"/>
        </emitter>
    </shape>
    <emitter type="point">
        <point""",
        1,
    )
    scene = load_scene(str(write_xml(tmp_path, text)))
    assert len(scene.lights) == 3
    area = 2 * 0.5 * 2 * 0.25
    light = scene.lights[0]
    np.testing.assert_allclose(light.position, [0, 1, 6], atol=1e-15)
    np.testing.assert_allclose(light.intensity, [2 * area, 4 * area, 8 * area])
    assert len(scene.meshes) == 5  # the emitting rectangle is gone
    warning = next(w for w in scene.warnings if "area light" in w)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if '"area"' in t)
    assert warning.startswith(f'{tmp_path / "scene.xml"}:{line}: <emitter type="area">')
    assert "radiance x area" in warning


def test_foreign_integrators_and_harmless_properties_are_warnings(tmp_path):
    text = XML.replace('<integrator type="specpoly">', '<integrator type="path">').replace(
        '<integer name="max_chain_length" value="2"/>', '<integer name="max_depth" value="8"/>'
    )
    fov = '<float name="fov" value="40"/>'
    text = text.replace(fov, fov + '<float name="near_clip" value="0.1"/>')
    scene = load_scene(str(write_xml(tmp_path, text)))
    assert scene.max_chain_length == 1
    assert any("integrator 'path' ignored" in w for w in scene.warnings)
    assert any("'near_clip' ignored" in w for w in scene.warnings)


def test_fov_axes_and_defaults(tmp_path):
    for axis, expected in [
        ("x", 40.0),
        ("diagonal", math.degrees(2 * math.atan(math.tan(math.radians(20)) * 64 / 80))),
        ("smaller", math.degrees(2 * math.atan(math.tan(math.radians(20)) * 64 / 48))),
        ("larger", 40.0),
    ]:
        text = XML.replace('name="fov_axis" value="y"', f'name="fov_axis" value="{axis}"')
        scene = load_scene(str(write_xml(tmp_path, text)))
        assert scene.camera.fov == pytest.approx(expected, rel=1e-12), axis


def test_mitsuba_06_names_and_defaults(tmp_path):
    text = """\
<scene version="0.6.0">
    <sensor type="perspective">
        <float name="fov" value="30"/>
        <transform name="toWorld"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
    </sensor>
    <shape type="sphere">
        <bsdf type="dielectric"><float name="intIOR" value="1.7"/></bsdf>
    </shape>
    <shape type="disk"><bsdf type="conductor"/></shape>
    <shape type="rectangle"/>
    <emitter type="point"><point name="position" x="0" y="0" z="3"/></emitter>
</scene>
"""
    scene = load_scene(str(write_xml(tmp_path, text)))
    (sphere, disk, floor) = (scene.materials[m.material] for m in scene.meshes)
    assert (sphere.type, sphere.int_ior, sphere.ext_ior) == ("dielectric", 1.7, 1.000277)
    assert disk.type == "conductor" and disk.complex_ior  # 0.6 conductors default to copper
    assert (floor.type, floor.albedo) == ("diffuse", (0.5, 0.5, 0.5))
    assert (scene.camera.width, scene.camera.height) == (768, 576)
    assert scene.lights[0].intensity == (1.0, 1.0, 1.0)


def line_with(text, marker):
    return next(i for i, t in enumerate(text.splitlines(), 1) if marker in t)


BAD = [
    # (old, new, message after "scene.xml:LINE: ", marker on that line)
    (
        '<bsdf type="conductor" id="mirror"/>',
        '<bsdf type="plastic" id="mirror"/>',
        '<bsdf type="plastic" id="mirror">: bsdf type \'plastic\' is not supported',
        '"plastic"',
    ),
    (
        '<ref id="mirror"/>',
        '<ref id="mirorr"/>',
        "<ref id=\"mirorr\">: unknown bsdf id 'mirorr'",
        "mirorr",
    ),
    (
        'value="$metal"',
        'value="$metl"',
        "<string name=\"material\">: undefined parameter '$metl'",
        "$metl",
    ),
    (
        '<string name="material" value="$metal"/>',
        '<string name="material" value="Pt"/>',
        "<string name=\"material\">: unknown conductor 'Pt'",
        '"Pt"',
    ),
    (
        '<float name="fov" value="40"/>',
        '<float name="fov" value="180"/>',
        '<float name="fov">: fov must be in (0, 180)',
        '"180"',
    ),
    (
        '<float name="fov" value="40"/>',
        '<float name="fov" value="nan"/>',
        "<float name=\"fov\">: 'value' must be finite",
        '"nan"',
    ),
    (
        '<float name="fov" value="40"/>',
        '<float name="fov" value="wide"/>',
        "<float name=\"fov\">: 'value' must be numbers",
        '"wide"',
    ),
    (
        '<integer name="height" value="48"/>',
        '<integer name="height" value="0"/>',
        '<integer name="height">: must be in [1, 65536]',
        '"height"',
    ),
    ('up="0, 0, 1"', 'up="0, -4, 3"', "<lookat>: up is parallel", "<lookat"),
    ('<scale value="3"/>', '<scale value="0"/>', "<scale>: a zero scale factor", "<scale"),
    (
        '<rotate x="1" angle="90"/>',
        '<rotate angle="90"/>',
        "<rotate>: the rotation axis is zero",
        "<rotate",
    ),
    (
        '<matrix value="1 0 0 0  0 1 0 0  0 0 1 0.5  0 0 0 1"/>',
        '<matrix value="1 0 0"/>',
        "<matrix>: 'value' needs 9 or 16 numbers",
        "<matrix",
    ),
    (
        '<string name="int_ior" value="water"/>',
        '<string name="int_ior" value="watr"/>',
        "<string name=\"int_ior\">: unknown material 'watr'",
        '"watr"',
    ),
    (
        '<float name="ext_ior" value="1.0"/>',
        '<float name="ext_ior" value="-1"/>',
        '<float name="ext_ior">: an index of refraction must be positive',
        '"-1"',
    ),
    (
        '<rgb name="reflectance" value="0.2, 0.4, 0.6"/>',
        '<spectrum name="reflectance" value="400:0.1, 700:0.5"/>',
        '<spectrum name="reflectance">: spectra with wavelengths',
        "400:0.1",
    ),
    (
        '<rgb name="reflectance" value="0.2, 0.4, 0.6"/>',
        '<texture name="reflectance" type="bitmap"/>',
        '<texture type="bitmap" name="reflectance">: unexpected inside <bsdf type="diffuse">',
        "bitmap",
    ),
    (
        '<rgb name="reflectance" value="0.2, 0.4, 0.6"/>',
        '<rgb name="albedo" value="0.5"/>',
        "<rgb name=\"albedo\">: unsupported property 'albedo'",
        '"albedo"',
    ),
    (
        '<string name="filename" value="tri.obj"/>',
        '<string name="filename" value="gone.obj"/>',
        '<string name="filename">: no such file',
        "gone.obj",
    ),
    (
        '<shape type="sphere">',
        '<shape type="cube">',
        "<shape type=\"cube\">: shape type 'cube'",
        '"cube"',
    ),
    (
        '<emitter type="point">\n        <point',
        '<emitter type="spot">\n        <point',
        "<emitter type=\"spot\">: emitter type 'spot' is not supported",
        '"spot"',
    ),
    (
        '<sensor type="perspective">',
        '<sensor type="orthographic">',
        "<sensor type=\"orthographic\">: sensor type 'orthographic'",
        "orthographic",
    ),
    (
        '<default name="res" value="64"/>',
        '<texture type="checkerboard" id="t"/>',
        '<texture type="checkerboard" id="t">: <texture> is not supported',
        "checkerboard",
    ),
    (
        '<integer name="segments" value="6"/>',
        '<integer name="segments" value="six"/>',
        "<integer name=\"segments\">: expected an integer, got 'six'",
        '"six"',
    ),
    (
        '<boolean name="flip_normals" value="true"/>',
        '<boolean name="flip_normals" value="yes"/>',
        '<boolean name="flip_normals">: expected true or false',
        '"yes"',
    ),
    (
        '<float name="radius" value="0.5"/>',
        '<float name="radius" value="0"/>',
        '<shape type="sphere">: radius must be positive',
        '<shape type="sphere">',
    ),
    (
        '<float name="radius" value="0.5"/>',
        '<float name="radius" value="1"/><float name="radius" value="2"/>',
        "<float name=\"radius\">: property 'radius' is given twice",
        '"radius"',
    ),
    (
        '<integer name="max_chain_length" value="2"/>',
        '<string name="chains" value="R,TX"/>',
        "<string name=\"chains\">: 'TX': unknown letter 'X'",
        "TX",
    ),
    (
        '<integer name="max_chain_length" value="2"/>',
        '<string name="chains" value="RRR"/><integer name="max_chain_length" value="2"/>',
        "<string name=\"chains\">: 'RRR' is longer than max_chain_length 2",
        "RRR",
    ),
]


@pytest.mark.parametrize(("old", "new", "message", "marker"), BAD, ids=[b[2][:50] for b in BAD])
def test_bad_xml_names_file_line_and_element(tmp_path, old, new, message, marker):
    assert old in XML
    text = XML.replace(old, new, 1)
    path = write_xml(tmp_path, text)
    with pytest.raises(SceneError) as error:
        load_scene(str(path))
    got = str(error.value)
    assert got == f"{path}:{line_with(text, marker)}: {message}" or got.startswith(
        f"{path}:{line_with(text, marker)}: {message}"
    ), got
    assert "\n" not in got


def test_malformed_xml_and_missing_parts(tmp_path):
    text = XML.replace(
        '<bsdf type="conductor" id="mirror"/>', '<bsdf type="conductor" id="mirror">'
    )
    path = write_xml(tmp_path, text)
    with pytest.raises(SceneError, match=r"scene\.xml:\d+: Opening and ending tag mismatch"):
        load_scene(str(path))
    start, end = XML.index("    <sensor"), XML.index("</sensor>") + len("</sensor>\n")
    path = write_xml(tmp_path, XML[:start] + XML[end:])
    with pytest.raises(SceneError, match=r"scene\.xml: the scene has no <sensor>$"):
        load_scene(str(path))
    path = write_xml(tmp_path, "<scenery/>")
    with pytest.raises(SceneError, match=r"scene\.xml:1: <scenery>: the root element must be"):
        load_scene(str(path))
    with pytest.raises(SceneError, match=r"^nothing\.xml: no such file$"):
        load_scene("nothing.xml")


def test_area_emitter_outside_a_shape_is_refused(tmp_path):
    text = XML.replace('<emitter type="point">', '<emitter type="area">', 1)
    with pytest.raises(SceneError, match=r"must be inside a <shape>"):
        load_scene(str(write_xml(tmp_path, text)))
