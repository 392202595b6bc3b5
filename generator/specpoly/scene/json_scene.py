"""The native JSON scene format (documented in docs/scenes.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import chains as chain_words
from . import meshes, shapes, transform
from .errors import SceneError
from .fields import Field
from .ior import CONDUCTORS, DIELECTRICS, PERFECT_MIRROR
from .located_json import loads
from .model import Camera, CameraKey, CameraPath, Material, PointLight, Scene

# Tessellations above this many cells per side (tens of millions of triangles) are typos.
MAX_RESOLUTION = 4096

SHAPE_KEYS = {
    "obj": {"file", "face_normals"},
    "ply": {"file", "face_normals"},
    "rectangle": {"resolution"},
    "disk": {"segments", "rings"},
    "sphere": {"segments", "rings", "center", "radius"},
    "cylinder": {"segments", "rows", "p0", "p1", "radius"},
    "heightfield": {"resolution", "waves", "bumps"},
}
COMMON_SHAPE_KEYS = {"type", "material", "transform", "flip_normals"}


def load_json(path: Path, label: str | None = None) -> Scene:
    """Loads a JSON scene file; mesh files are found relative to it.

    Args:
        path: the file.
        label: how messages name the file (default: the path as given).

    Raises:
        SceneError: for anything wrong, with file, line and field.
    """
    label = label if label is not None else str(path)
    if not path.is_file():
        raise SceneError(f"{label}: no such file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise SceneError(f"{label}: cannot read the file ({error})") from None
    try:
        data = loads(text)
    except json.JSONDecodeError as error:
        raise SceneError(f"{label}:{error.lineno}: {error.msg} (column {error.colno})") from None
    return parse(Field.root(data, label), path.parent, Path(label).parent)


def parse(root: Field, base: Path, label_base: Path) -> Scene:
    """Builds a Scene from the parsed document.

    Args:
        root: the document.
        base: the folder that mesh file names are relative to.
        label_base: the same folder as the user named it, for messages.
    """
    root.object(
        allowed={"camera", "lights", "materials", "shapes", "integrator"},
        required=("camera", "lights", "materials", "shapes"),
    )
    camera, path = parse_camera(root["camera"])
    lights = [parse_light(f) for f in root["lights"].items(min_length=1)]
    materials = parse_materials(root["materials"])
    scene = Scene([], materials, lights, camera, name=root.file, camera_path=path)
    for f in root["shapes"].items(min_length=1):
        loaded = parse_shape(f, materials, base, label_base)
        scene.meshes.append(loaded.mesh)
        scene.skipped_triangles += loaded.skipped
        scene.warnings += loaded.warnings
    integrator = root.get("integrator")
    if integrator is not None:
        parse_integrator(integrator, scene)
    return scene


def parse_camera(f: Field) -> tuple[Camera, CameraPath | None]:
    """The ``camera`` object, and its ``path`` when it is animated."""
    animated = "path" in f
    f.object(
        allowed={"origin", "target", "up", "fov", "width", "height", "path"},
        required=() if animated else ("origin", "target"),
    )
    keys = parse_camera_keys(f["path"]) if animated else []
    for name in ("origin", "target"):
        if animated and name in f:
            raise f[name].error("not allowed with a path (each key gives origin and target)")
    camera = Camera(
        origin=keys[0].origin if animated else f["origin"].vector(),
        target=keys[0].target if animated else f["target"].vector(),
        up=f["up"].vector() if "up" in f else (0.0, 0.0, 1.0),
        fov=f["fov"].number() if "fov" in f else 40.0,
        width=f["width"].integer() if "width" in f else 256,
        height=f["height"].integer() if "height" in f else 256,
    )
    path = CameraPath(tuple(keys)) if animated else None
    # The path's keys are checked first: with a path, a bad origin or target is a key's.
    problem = path.problem(camera) if path else None
    if problem:
        raise _path_field(f["path"], problem[0]).error(problem[1])
    problem = camera.problem()
    if problem:
        name, message = problem
        raise (f[name] if name in f else f).error(message if name in f else f"{name} {message}")
    return camera, path


def parse_camera_keys(f: Field) -> list[CameraKey]:
    """The keys of ``camera.path``: ``{"frame", "origin", "target"}`` each."""
    keys = []
    for key in f.items(min_length=1):
        key.object(allowed=(), required=("frame", "origin", "target"))
        keys.append(
            CameraKey(key["frame"].integer(), key["origin"].vector(), key["target"].vector())
        )
    return keys


def _path_field(path: Field, name: str) -> Field:
    """The field of ``camera.path`` that CameraPath.problem names (``[2].frame``, ``[1]``)."""
    index, _, member = name.removeprefix("[").partition("]")
    key = path[int(index)] if index else path
    member = member.removeprefix(".")
    return key[member] if member and member in key else key


def parse_light(f: Field) -> PointLight:
    """One element of ``lights``."""
    f.object(allowed={"type", "position", "intensity"}, required=("position", "intensity"))
    if "type" in f:
        f["type"].choice(["point"])
    return PointLight(f["position"].vector(), f["intensity"].rgb())


def ior(f: Field) -> float:
    """An index of refraction: a positive number or a name from the table."""
    if isinstance(f.value, str):
        name = f.value.lower()
        if name not in DIELECTRICS:
            raise f.error(f"unknown material '{f.value}' (known: {', '.join(DIELECTRICS)})")
        return DIELECTRICS[name]
    return f.number(low=0, open_low=True)


def parse_materials(f: Field) -> dict[str, Material]:
    """The ``materials`` object: name -> material."""
    f.object()
    out = {}
    for name in f.keys():
        m = f[name]
        if not name:
            raise m.error("a material name must not be empty")
        m.object(required=("type",))
        kind = m["type"].choice(["diffuse", "conductor", "dielectric"])
        if kind == "diffuse":
            m.object(allowed={"type", "albedo"})
            albedo = m["albedo"].rgb() if "albedo" in m else (0.5, 0.5, 0.5)
            if max(albedo) > 1:
                raise m["albedo"].error(
                    f"an albedo above 1 reflects more light than it receives ({max(albedo):g})"
                )
            out[name] = Material(name, "diffuse", albedo=albedo)
        elif kind == "conductor":
            out[name] = parse_conductor(name, m)
        else:
            m.object(allowed={"type", "int_ior", "ext_ior", "specular"})
            out[name] = Material(
                name,
                "dielectric",
                specular=m["specular"].rgb() if "specular" in m else (1.0, 1.0, 1.0),
                int_ior=ior(m["int_ior"]) if "int_ior" in m else 1.5,
                ext_ior=ior(m["ext_ior"]) if "ext_ior" in m else 1.0,
            )
    return out


def parse_conductor(name: str, m: Field) -> Material:
    """A conductor: a perfect mirror, a named metal, or explicit eta and k."""
    m.object(allowed={"type", "material", "eta", "k", "specular"})
    specular = m["specular"].rgb() if "specular" in m else (1.0, 1.0, 1.0)
    if "material" in m:
        if "eta" in m or "k" in m:
            raise m.error("give either material or eta and k, not both")
        metal = m["material"].string()
        if metal == PERFECT_MIRROR:
            return Material(name, "conductor", specular=specular)
        if metal not in CONDUCTORS:
            known = ", ".join([*CONDUCTORS, PERFECT_MIRROR])
            raise m["material"].error(f"unknown conductor '{metal}' (known: {known})")
        eta, k = CONDUCTORS[metal]
        return Material(name, "conductor", specular=specular, complex_ior=True, eta=eta, k=k)
    if "eta" in m or "k" in m:
        if "eta" not in m or "k" not in m:
            raise m.error("a conductor needs both eta and k (or neither, for a perfect mirror)")
        eta = m["eta"].rgb(low=None)
        for i, e in enumerate(eta):
            if e <= 0:
                where = m["eta"][i] if isinstance(m["eta"].value, list) else m["eta"]
                raise where.error(f"an index of refraction must be positive, got {e:g}")
        return Material(
            name, "conductor", specular=specular, complex_ior=True, eta=eta, k=m["k"].rgb()
        )
    return Material(name, "conductor", specular=specular)


def _resolution(f: Field, key: str, default: int, low: int) -> int:
    if key not in f:
        return default
    n = f[key].integer(low=low)
    if n > MAX_RESOLUTION:
        raise f[key].error(f"must be <= {MAX_RESOLUTION}, got {n}")
    return n


def parse_transform(f: Field) -> transform.Matrix:
    """A ``transform`` list, applied first to last."""
    steps = []
    for step in f.items():
        step.object(allowed={"translate", "scale", "rotate", "matrix", "lookat"})
        if len(step.keys()) != 1:
            raise step.error(
                "each transform step has exactly one of translate, scale, rotate, matrix, lookat"
            )
        (kind,) = step.keys()
        s = step[kind]
        if kind == "translate":
            steps.append(transform.translate(s.vector(), s.where))
        elif kind == "scale":
            factor = s.vector() if isinstance(s.value, list) else s.number()
            steps.append(transform.scale(factor, s.where))
        elif kind == "rotate":
            s.object(required=("axis", "angle"))
            steps.append(transform.rotate(s["axis"].vector(), s["angle"].number(), s.where))
        elif kind == "matrix":
            values = [e.number() for e in s.items()]
            steps.append(transform.from_rows(values, s.where))
        else:
            s.object(allowed={"origin", "target", "up"}, required=("origin", "target", "up"))
            steps.append(
                transform.lookat(
                    s["origin"].vector(), s["target"].vector(), s["up"].vector(), s.where
                )
            )
    return transform.compose(steps)


def parse_waves(f: Field) -> list[shapes.Wave]:
    """A heightfield's ``waves`` list."""
    waves = []
    for w in f.items():
        w.object(allowed={"direction", "phase"}, required=("amplitude", "wavelength"))
        direction = w["direction"].vector(2) if "direction" in w else (1.0, 0.0)
        if not any(direction):
            raise w["direction"].error("is zero")
        waves.append(
            shapes.Wave(
                amplitude=w["amplitude"].number(),
                wavelength=w["wavelength"].number(low=0, open_low=True),
                direction=direction,
                phase=w["phase"].number() if "phase" in w else 0.0,
            )
        )
    return waves


def parse_bumps(f: Field) -> list[shapes.Bumps]:
    """A heightfield's ``bumps``: one object or a list of them."""
    out = []
    for b in f.items() if isinstance(f.value, list) else [f]:
        b.object(allowed={"seed"}, required=("count", "amplitude", "radius"))
        out.append(
            shapes.Bumps(
                count=b["count"].integer(low=1),
                amplitude=b["amplitude"].number(),
                radius=b["radius"].number(low=0, open_low=True),
                seed=b["seed"].integer(low=0) if "seed" in b else 0,
            )
        )
    return out


def parse_shape(
    f: Field, materials: dict[str, Material], base: Path, label_base: Path
) -> meshes.Loaded:
    """One element of ``shapes``, tessellated or loaded and placed in the world."""
    f.object(required=("type", "material"))
    kind = f["type"].choice(SHAPE_KEYS)
    f.object(allowed=COMMON_SHAPE_KEYS | SHAPE_KEYS[kind])
    material = f["material"].string()
    if material not in materials:
        known = ", ".join(f"'{m}'" for m in materials) or "none defined"
        raise f["material"].error(f"unknown material '{material}' (known: {known})")

    local = np.eye(4)
    skipped, warnings = 0, []
    if kind in ("obj", "ply"):
        name = f["file"].string()
        path = base / name
        label = str(label_base / name)
        if not path.is_file():
            raise f["file"].error(f"no such file '{label}'")
        if path.suffix.lower() != f".{kind}":
            raise f["file"].error(f"a '{kind}' shape needs a .{kind} file, got '{name}'")
        loaded = meshes.load(path, label)
        mesh, skipped, warnings = loaded.mesh, loaded.skipped, loaded.warnings
        if "face_normals" in f and f["face_normals"].boolean():
            mesh = meshes.flat_shaded(mesh)
    elif kind == "rectangle":
        mesh = shapes.rectangle(_resolution(f, "resolution", 1, 1))
    elif kind == "disk":
        mesh = shapes.disk(_resolution(f, "segments", 64, 3), _resolution(f, "rings", 1, 1))
    elif kind == "sphere":
        mesh = shapes.sphere(_resolution(f, "segments", 64, 3), _resolution(f, "rings", 32, 2))
        center = f["center"].vector() if "center" in f else (0.0, 0.0, 0.0)
        radius = f["radius"].number(low=0, open_low=True) if "radius" in f else 1.0
        local = shapes.sphere_at(center, radius, f.where)
    elif kind == "cylinder":
        mesh = shapes.cylinder(_resolution(f, "segments", 64, 3), _resolution(f, "rows", 1, 1))
        p0 = f["p0"].vector() if "p0" in f else (0.0, 0.0, 0.0)
        p1 = f["p1"].vector() if "p1" in f else (0.0, 0.0, 1.0)
        radius = f["radius"].number(low=0, open_low=True) if "radius" in f else 1.0
        local = shapes.cylinder_between(p0, p1, radius, f.where)
    else:
        waves = parse_waves(f["waves"]) if "waves" in f else []
        bumps = parse_bumps(f["bumps"]) if "bumps" in f else []
        mesh = shapes.heightfield(_resolution(f, "resolution", 64, 1), waves, bumps)

    if "flip_normals" in f and f["flip_normals"].boolean():
        mesh = mesh.flipped()
    world = parse_transform(f["transform"]) if "transform" in f else np.eye(4)
    mesh = mesh.transformed(world @ local).with_material(material)
    if not (np.all(np.isfinite(mesh.positions)) and np.all(np.isfinite(mesh.normals))):
        raise (f["transform"] if "transform" in f else f).error(
            "the transformed shape has non-finite coordinates"
        )
    return meshes.Loaded(mesh, skipped, warnings)


def parse_integrator(f: Field, scene: Scene) -> None:
    """The ``integrator`` object: chain length, dielectric reflection and explicit chains."""
    f.object(allowed={"max_chain_length", "dielectric_reflection", "chains"})
    if "dielectric_reflection" in f:
        scene.dielectric_reflection = f["dielectric_reflection"].boolean()
    words = None
    if "chains" in f:
        words = [c.string() for c in f["chains"].items(min_length=1)]
    if "max_chain_length" in f:
        scene.max_chain_length = f["max_chain_length"].integer(low=1)
    elif words:
        # Explicit chains without a length: the length is whatever they need.
        scene.max_chain_length = max(len(w) for w in words)
    if words is None:
        return
    letters = chain_words.available_letters(scene)
    for i, (word, c) in enumerate(zip(words, f["chains"].items())):
        problem = chain_words.chain_problem(word, letters, scene.max_chain_length)
        if problem is None and word in words[:i]:
            problem = f"'{word}' is listed twice"
        if problem:
            raise c.error(problem)
    scene.chains = words
