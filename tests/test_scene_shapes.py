"""Tessellated shapes, transforms and mesh files (OBJ through tinyobjloader, PLY via plyfile)."""

from __future__ import annotations

import math

import numpy as np
import plyfile
import pytest

from specpoly.scene import SceneError, shapes, transform
from specpoly.scene.meshes import flat_shaded, load, prepare
from specpoly.scene.model import Camera, Material, PointLight, Scene


def geometric_normals(mesh):
    p = mesh.positions[mesh.triangles]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def assert_wound_like_normals(mesh):
    facing = (geometric_normals(mesh) * mesh.normals[mesh.triangles].sum(1)).sum(1)
    assert np.all(facing > 0)


def assert_unit(normals):
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-12)


# Analytic shapes.


def test_sphere_normals_are_the_positions_and_point_outward():
    mesh = shapes.sphere(24, 12)
    assert_unit(mesh.positions)
    np.testing.assert_allclose(mesh.normals, mesh.positions, atol=1e-15)
    centres = mesh.positions[mesh.triangles].mean(1)
    assert np.all((geometric_normals(mesh) * centres).sum(1) > 0)
    assert_wound_like_normals(mesh)
    # Every triangle has area: the poles are fans, not collapsed quads.
    assert mesh.areas().min() > 0


@pytest.mark.parametrize(
    ("make", "exact"),
    [
        (lambda n: shapes.disk(n, 1), math.pi),
        (lambda n: shapes.sphere(n, n // 2), 4 * math.pi),
        (lambda n: shapes.cylinder(n, 1), 2 * math.pi),
    ],
)
def test_tessellated_areas_converge_quadratically(make, exact):
    errors = [abs(make(n).area() - exact) for n in (16, 32, 64, 128)]
    assert errors[-1] < 2e-3 * exact
    for coarse, fine in zip(errors, errors[1:]):
        assert 3.5 < coarse / fine < 4.5  # O(1/n^2) for inscribed polygons


def test_rectangle_and_disk_are_flat_with_normal_z():
    for mesh in (shapes.rectangle(3), shapes.disk(12, 3)):
        assert np.all(mesh.positions[:, 2] == 0)
        assert np.all(mesh.normals == [0, 0, 1])
        assert_wound_like_normals(mesh)
    rect = shapes.rectangle(3)
    assert rect.area() == pytest.approx(4.0, abs=1e-14)
    assert len(rect.triangles) == 18
    assert rect.positions[:, :2].min() == -1 and rect.positions[:, :2].max() == 1
    assert np.abs(np.linalg.norm(shapes.disk(12, 3).positions, axis=1)).max() == pytest.approx(1)


def test_cylinder_is_open_radial_and_spans_zero_to_one():
    mesh = shapes.cylinder(16, 3)
    r = np.linalg.norm(mesh.positions[:, :2], axis=1)
    np.testing.assert_allclose(r, 1.0, atol=1e-15)
    assert mesh.positions[:, 2].min() == 0 and mesh.positions[:, 2].max() == 1
    np.testing.assert_allclose(mesh.normals[:, :2], mesh.positions[:, :2], atol=1e-15)
    assert np.all(mesh.normals[:, 2] == 0)
    assert len(mesh.triangles) == 2 * 16 * 3
    assert_wound_like_normals(mesh)


def test_flipped_shapes_face_the_other_way():
    mesh = shapes.sphere(8, 4)
    flipped = mesh.flipped()
    np.testing.assert_array_equal(flipped.normals, -mesh.normals)
    assert_wound_like_normals(flipped)
    centres = mesh.positions[mesh.triangles].mean(1)
    assert np.all((geometric_normals(flipped) * centres).sum(1) < 0)


def test_heightfield_normals_match_numerical_gradients():
    wave = shapes.Wave(0.05, 0.7, (1.0, 2.0), 0.3)
    bumps = shapes.Bumps(20, 0.02, 0.1, seed=3)
    mesh = shapes.heightfield(40, [wave], [bumps])
    assert len(mesh.triangles) == 2 * 40 * 40
    assert_unit(mesh.normals)
    assert_wound_like_normals(mesh)
    # Central differences of the evaluated height at the vertices.
    x, y = mesh.positions[:, 0], mesh.positions[:, 1]
    e = 1e-6

    def height(x, y):
        return wave.evaluate(x, y)[0] + bumps.evaluate(x, y)[0]

    hx = (height(x + e, y) - height(x - e, y)) / (2 * e)
    hy = (height(x, y + e) - height(x, y - e)) / (2 * e)
    expected = np.stack([-hx, -hy, np.ones_like(x)], 1)
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(mesh.normals, expected, atol=1e-6)
    np.testing.assert_allclose(mesh.positions[:, 2], height(x, y), atol=1e-15)


def test_bumps_are_seeded():
    a = shapes.heightfield(10, bumps=[shapes.Bumps(30, 0.01, 0.1, seed=5)])
    b = shapes.heightfield(10, bumps=[shapes.Bumps(30, 0.01, 0.1, seed=5)])
    c = shapes.heightfield(10, bumps=[shapes.Bumps(30, 0.01, 0.1, seed=6)])
    np.testing.assert_array_equal(a.positions, b.positions)
    assert not np.array_equal(a.positions, c.positions)


# Transforms, against points computed by hand.


def test_transform_steps_on_hand_computed_points():
    p = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 3.0]])
    np.testing.assert_allclose(
        transform.apply_points(transform.translate([1, 2, 3]), p), [[2, 2, 3], [1, 4, 6]]
    )
    np.testing.assert_allclose(
        transform.apply_points(transform.scale([2, 3, 4]), p), [[2, 0, 0], [0, 6, 12]]
    )
    np.testing.assert_allclose(
        transform.apply_points(transform.rotate([0, 0, 1], 90), p),
        [[0, 1, 0], [-2, 0, 3]],
        atol=1e-15,
    )
    np.testing.assert_allclose(
        transform.apply_points(transform.rotate([1, 0, 0], 90), p),
        [[1, 0, 0], [0, -3, 2]],
        atol=1e-15,
    )
    m = transform.from_rows([1, 0, 0, 5, 0, 1, 0, 6, 0, 0, 1, 7, 0, 0, 0, 1])
    np.testing.assert_allclose(transform.apply_points(m, p), [[6, 6, 7], [5, 8, 10]])


def test_composition_applies_the_first_step_first():
    m = transform.compose([transform.translate([1, 0, 0]), transform.rotate([0, 0, 1], 90)])
    np.testing.assert_allclose(transform.apply_points(m, np.zeros((1, 3))), [[0, 1, 0]], atol=1e-15)
    m = transform.compose([transform.rotate([0, 0, 1], 90), transform.translate([1, 0, 0])])
    np.testing.assert_allclose(transform.apply_points(m, np.zeros((1, 3))), [[1, 0, 0]], atol=1e-15)


def test_lookat_points_local_z_at_the_target():
    m = transform.lookat([1, 2, 3], [1, 2, -7], [0, 1, 0])
    np.testing.assert_allclose(transform.apply_points(m, np.zeros((1, 3))), [[1, 2, 3]])
    np.testing.assert_allclose(transform.apply_vectors(m, np.array([[0, 0, 1.0]])), [[0, 0, -1]])
    np.testing.assert_allclose(transform.apply_vectors(m, np.array([[0, 1, 0.0]])), [[0, 1, 0]])
    # Mitsuba's frame: +x is up x direction (the left of the image).
    np.testing.assert_allclose(transform.apply_vectors(m, np.array([[1, 0, 0.0]])), [[-1, 0, 0]])


def test_normals_use_the_inverse_transpose():
    mesh = shapes.sphere(12, 6)
    m = transform.compose([transform.scale([1, 4, 0.5]), transform.rotate([1, 1, 0], 30)])
    moved = mesh.transformed(m)
    assert_unit(moved.normals)
    assert_wound_like_normals(moved)
    # An ellipsoid's normal is the gradient of x^T A x, A = (M M^T)^-1 for the linear part M.
    linear = m[:3, :3]
    gradient = moved.positions @ np.linalg.inv(linear @ linear.T)
    gradient /= np.linalg.norm(gradient, axis=1, keepdims=True)
    np.testing.assert_allclose(moved.normals, gradient, atol=1e-12)


def test_mirroring_transforms_keep_windings_consistent():
    moved = shapes.sphere(8, 4).transformed(transform.scale([-1, 1, 1]))
    assert transform.is_mirroring(transform.scale([-1, 1, 1]))
    assert_wound_like_normals(moved)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: transform.translate([0, math.nan, 0], "f.json:3: t"), "f.json:3: t: the offset"),
        (lambda: transform.scale(0.0, "s"), "s: a zero scale factor"),
        (lambda: transform.scale([1, math.inf, 1], "s"), "s: the scale must be finite"),
        (lambda: transform.rotate([0, 0, 0], 10, "r"), "r: the rotation axis is zero"),
        (lambda: transform.rotate([0, 0, 1], math.nan, "r"), "r: the angle must be finite"),
        (lambda: transform.from_rows([1] * 15, "m"), "m: expected 16 numbers"),
        (lambda: transform.from_rows([1, 0, 0, 0] * 4, "m"), "m: the last row must be 0 0 0 1"),
        (lambda: transform.from_rows([0] * 15 + [1], "m"), "m: the transform is singular"),
        (lambda: transform.lookat([0, 0, 0], [0, 0, 0], [0, 1, 0], "l"), "l: origin and target"),
        (lambda: transform.lookat([0, 0, 0], [0, 1, 0], [0, 2, 0], "l"), "l: up is parallel"),
    ],
)
def test_bad_transforms_name_the_field(build, message):
    with pytest.raises(SceneError) as error:
        build()
    assert str(error.value).startswith(message)


def test_scene_transform_moves_everything_and_keeps_the_image():
    mesh = shapes.rectangle(1).with_material("m")
    scene = Scene(
        [mesh],
        {"m": Material("m", "diffuse")},
        [PointLight((0.0, 0.0, 2.0), (4.0, 4.0, 4.0))],
        Camera((0.0, -3.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        name="t",
    )
    for m, s in [
        (transform.translate([1e3, -1e3, 1e3]), 1.0),
        (transform.scale(1e-3), 1e-3),
        (transform.compose([transform.rotate([0, 1, 0], 30), transform.scale(1e3)]), 1e3),
    ]:
        moved = scene.transformed(m)
        flat, original = moved.to_runtime(), scene.to_runtime()
        np.testing.assert_allclose(
            flat["positions"], transform.apply_points(m, original["positions"]), rtol=1e-15
        )
        np.testing.assert_allclose(
            flat["lights"][0]["intensity"], np.multiply(4.0, s * s), rtol=1e-12
        )
        cam = flat["camera"]
        np.testing.assert_allclose(
            np.subtract(cam["target"], cam["origin"]),
            transform.apply_vectors(m, np.array([[0.0, 3.0, -1.0]]))[0],
            rtol=1e-9,
            atol=1e-12 * max(s, 1),
        )
        np.testing.assert_array_equal(flat["triangles"], original["triangles"])
    assert scene.with_resolution(64, 32).to_runtime()["camera"]["width"] == 64
    with pytest.raises(SceneError, match="t: resolution must be positive"):
        scene.with_resolution(0, 32)


# Mesh files.

CUBE_OBJ = """\
# a unit cube, quads, no normals
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
"""


def test_obj_without_normals_gets_outward_area_weighted_normals(tmp_path):
    path = tmp_path / "cube.obj"
    path.write_text(CUBE_OBJ)
    loaded = load(path, "cube.obj")
    mesh = loaded.mesh
    assert mesh.positions.shape == (8, 3) and len(mesh.triangles) == 12
    assert mesh.triangles.dtype == np.int32
    assert mesh.area() == pytest.approx(6.0)
    assert np.all((mesh.normals * (mesh.positions - 0.5)).sum(1) > 0)  # outward
    assert_unit(mesh.normals)
    assert_wound_like_normals(mesh)
    assert loaded.skipped == 0 and loaded.warnings == []


def test_area_weighted_normals_of_an_octahedron_point_along_the_axes(tmp_path):
    # By symmetry each vertex normal is its position; the big faces outweigh a small one.
    corners = ["1 0 0", "-1 0 0", "0 1 0", "0 -1 0", "0 0 1", "0 0 -1"]
    faces = ["1 3 5", "3 2 5", "2 4 5", "4 1 5", "3 1 6", "2 3 6", "4 2 6", "1 4 6"]
    path = tmp_path / "octahedron.obj"
    path.write_text("".join(f"v {c}\n" for c in corners) + "".join(f"f {f}\n" for f in faces))
    mesh = load(path, "octahedron.obj").mesh
    np.testing.assert_allclose(mesh.normals, mesh.positions, atol=1e-15)
    assert_wound_like_normals(mesh)


def test_obj_normals_round_trip_with_unified_vertices(tmp_path):
    # Two triangles sharing positions but not normals, negative (relative) indices, a comment.
    text = """\
v 0 0 0
v 1 0 0
v 0 1 0
vn 0 0 1
vn 0 0.6 0.8
f 1//1 2//1 3//2
f -3//2 -2//2 -1//2
"""
    path = tmp_path / "m.obj"
    path.write_text(text)
    mesh = load(path, "m.obj").mesh
    assert len(mesh.positions) == 5  # (1,1) (2,1) (3,2) (1,2) (2,2)
    pairs = {(tuple(p), tuple(n)) for p, n in zip(mesh.positions, mesh.normals)}
    assert ((0.0, 1.0, 0.0), (0.0, 0.6, 0.8)) in pairs
    assert ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)) in pairs
    assert ((0.0, 0.0, 0.0), (0.0, 0.6, 0.8)) in pairs
    assert_unit(mesh.normals)


def test_obj_values_are_read_in_double(tmp_path):
    path = tmp_path / "d.obj"
    path.write_text("v 0.1 1000.000001 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    mesh = load(path, "d.obj").mesh
    assert 1000.000001 in mesh.positions[:, 1]
    assert 0.1 in mesh.positions[:, 0]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "bad.obj:2: vertex position is not finite"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 1e999\nf 1 2 3\n", "bad.obj:3: vertex position is not finite"),
        ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", "bad.obj:2: vertex position needs three numbers"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "bad.obj:4: vertex index 7 is out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "bad.obj:4: a face needs at least three"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n",
            "bad.obj:4: zero vertex normal (used by the face on line 5)",
        ),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 inf 1\nf 1 2 3\n", "bad.obj:4: vertex normal is not"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 2 3\n",
            "bad.obj:6: face without vertex normals",
        ),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 0 2\n", "bad.obj:4: Failed parse"),
        (
            "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\ng b\nusemtl m\nf 1 2 3\no c\nf 1 2 3\nf 3 2 9\n",
            "bad.obj:10: vertex index 9 is out of range (the file has 3 positions)",
        ),
        ("v 0 0 0\n", "bad.obj: the mesh has no faces"),
        ("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "bad.obj: every face has zero area"),
    ],
)
def test_bad_obj_files_name_file_and_line(tmp_path, text, message):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(SceneError) as error:
        load(path, "bad.obj")
    assert str(error.value).startswith(message), str(error.value)


def test_missing_mesh_file_is_named(tmp_path):
    with pytest.raises(SceneError, match=r"^gone\.obj: no such file"):
        load(tmp_path / "gone.obj", "gone.obj")
    with pytest.raises(SceneError, match=r"^m\.stl: unknown mesh format"):
        (tmp_path / "m.stl").write_text("solid")
        load(tmp_path / "m.stl", "m.stl")


def write_ply(path, positions, faces, normals=None, text=True):
    fields = [("x", "f8"), ("y", "f8"), ("z", "f8")]
    if normals is not None:
        fields += [("nx", "f8"), ("ny", "f8"), ("nz", "f8")]
    vertex = np.empty(len(positions), dtype=fields)
    for i, c in enumerate("xyz"):
        vertex[c] = positions[:, i]
        if normals is not None:
            vertex["n" + c] = normals[:, i]
    face = np.empty(len(faces), dtype=[("vertex_indices", "i4", (len(faces[0]),))])
    face["vertex_indices"] = faces
    elements = [
        plyfile.PlyElement.describe(vertex, "vertex"),
        plyfile.PlyElement.describe(face, "face"),
    ]
    plyfile.PlyData(elements, text=text).write(str(path))


@pytest.mark.parametrize("text", [True, False])
def test_ply_round_trip(tmp_path, text):
    sphere = shapes.sphere(10, 5)
    path = tmp_path / "s.ply"
    write_ply(path, sphere.positions, sphere.triangles, sphere.normals, text=text)
    mesh = load(path, "s.ply").mesh
    np.testing.assert_allclose(mesh.positions, sphere.positions, atol=1e-15)
    np.testing.assert_allclose(mesh.normals, sphere.normals, atol=1e-15)
    np.testing.assert_array_equal(mesh.triangles, sphere.triangles)


def test_ply_quads_are_split_and_normals_computed(tmp_path):
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    path = tmp_path / "q.ply"
    write_ply(path, positions, np.array([[0, 1, 2, 3]]))
    mesh = load(path, "q.ply").mesh
    assert len(mesh.triangles) == 2
    np.testing.assert_allclose(mesh.normals, [[0, 0, 1]] * 4)


def test_ply_zero_normal_names_the_vertex(tmp_path):
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    normals = np.array([[0, 0, 1], [0, 0, 0], [0, 0, 1]], dtype=float)
    path = tmp_path / "z.ply"
    write_ply(path, positions, np.array([[0, 1, 2]]), normals)
    with pytest.raises(SceneError, match=r"^z\.ply: vertex 1: zero vertex normal"):
        load(path, "z.ply")
    (tmp_path / "broken.ply").write_text("ply\nformat ascii 1.0\nelement vertex x\n")
    with pytest.raises(SceneError, match=r"^broken\.ply: "):
        load(tmp_path / "broken.ply", "broken.ply")


def test_zero_area_triangles_are_skipped_and_counted():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], dtype=float)
    triangles = np.array([[0, 1, 2], [0, 1, 3], [1, 1, 2]])
    loaded = prepare(positions, None, triangles, "m.obj")
    assert loaded.skipped == 2
    assert loaded.warnings == ["m.obj: 2 zero-area triangles skipped"]
    assert len(loaded.mesh.triangles) == 1 and len(loaded.mesh.positions) == 3


def test_windings_follow_the_given_normals():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    normals = np.array([[0, 0, -1.0]] * 3)
    loaded = prepare(positions, normals, np.array([[0, 1, 2]]), "m.obj")
    assert_wound_like_normals(loaded.mesh)
    assert "1 triangles rewound" in loaded.warnings[0]


def test_flat_shading_uses_face_normals():
    mesh = flat_shaded(shapes.sphere(8, 4))
    assert len(mesh.positions) == 3 * len(mesh.triangles)
    g = geometric_normals(mesh)
    g /= np.linalg.norm(g, axis=1, keepdims=True)
    np.testing.assert_allclose(mesh.normals[mesh.triangles[:, 0]], g)
