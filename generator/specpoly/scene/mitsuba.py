"""Import of Mitsuba XML scenes (version 3 names; the camelCase names of 0.6 are accepted too).

What is read, what is approximated and what is refused is listed in docs/scenes.md. Errors name
the file, the line and the element, e.g. ``scene.xml:14: <bsdf type="plastic">: ...``.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np

from . import meshes, shapes, transform
from .chains import available_letters, chain_problem
from .errors import SceneError
from .ior import CONDUCTORS, DIELECTRICS, PERFECT_MIRROR
from .model import Camera, Material, Mesh, PointLight, Scene

# Mitsuba 0.6 spelled some properties in camelCase.
_ALIASES = {
    "toWorld": "to_world",
    "intIOR": "int_ior",
    "extIOR": "ext_ior",
    "fovAxis": "fov_axis",
    "flipNormals": "flip_normals",
    "faceNormals": "face_normals",
    "specularReflectance": "specular_reflectance",
    "specularTransmittance": "specular_transmittance",
    "maxDepth": "max_depth",
    "nearClip": "near_clip",
    "farClip": "far_clip",
    "focusDistance": "focus_distance",
}
_VALUE_TAGS = {
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "srgb",
    "spectrum",
    "point",
    "vector",
    "transform",
}
_OBJECT_TAGS = {
    "bsdf",
    "emitter",
    "film",
    "sampler",
    "rfilter",
    "texture",
    "medium",
    "ref",
    "shape",
    "sensor",
    "integrator",
}
# Properties that change nothing this renderer models: read, reported once as a warning.
_HARMLESS = {
    "sensor": {
        "near_clip",
        "far_clip",
        "focus_distance",
        "shutter_open",
        "shutter_close",
        "srf",
        "principal_point_offset_x",
        "principal_point_offset_y",
    },
    "film": {
        "file_format",
        "pixel_format",
        "component_format",
        "banner",
        "high_quality_edges",
        "sample_border",
        "compensate",
        "attach_log",
    },
}
# Extension properties for the tessellation of analytic shapes (not Mitsuba's).
_TESSELLATION = {
    "rectangle": {"resolution": 1},
    "disk": {"segments": 64, "rings": 1},
    "sphere": {"segments": 64, "rings": 32},
    "cylinder": {"segments": 64, "rows": 1},
}
DEFAULT_MATERIAL = "__default_diffuse"


def _describe(el: object) -> str:
    attrs = "".join(f' {k}="{el.get(k)}"' for k in ("type", "name", "id") if el.get(k))
    return f"<{el.tag}{attrs}>"


def _numbers(text: str) -> list[float]:
    return [float(t) for t in re.split(r"[,\s]+", text.strip()) if t]


class _Props:
    """The named properties of one plugin element, read once each; the rest are errors."""

    def __init__(self, importer: _Importer, el: object) -> None:
        self.imp, self.el = importer, el
        self.values: dict[str, object] = {}
        self.objects: list[object] = []
        for child in el:
            if not isinstance(child.tag, str):
                continue  # comments and processing instructions
            if child.tag in _VALUE_TAGS:
                name = importer.attr(child, "name")
                name = _ALIASES.get(name, name)
                if name in self.values:
                    raise importer.fail(child, f"property '{name}' is given twice")
                self.values[name] = child
            elif child.tag in _OBJECT_TAGS:
                self.objects.append(child)
            else:
                raise importer.fail(child, f"unknown element inside {_describe(el)}")
        self.used: set[str] = set()

    def __contains__(self, name: str) -> bool:
        return name in self.values

    def _take(self, name: str, tags: set[str]) -> object | None:
        el = self.values.get(name)
        if el is None:
            return None
        self.used.add(name)
        if el.tag not in tags:
            raise self.imp.fail(el, f"expected {' or '.join(sorted(tags))} for '{name}'")
        return el

    def float(self, name: str, default: float | None = None) -> float | None:
        el = self._take(name, {"float"})
        return default if el is None else self.imp.number(el)

    def integer(self, name: str, default: int, low: int = 1, high: int = 4096) -> int:
        el = self._take(name, {"integer"})
        if el is None:
            return default
        text = self.imp.attr(el, "value")
        if not re.fullmatch(r"[+-]?\d+", text.strip()):
            raise self.imp.fail(el, f"expected an integer, got '{text}'")
        value = int(text)
        if value < low or value > high:
            raise self.imp.fail(el, f"must be in [{low}, {high}], got {value}")
        return value

    def boolean(self, name: str, default: bool) -> bool:
        el = self._take(name, {"boolean"})
        if el is None:
            return default
        text = self.imp.attr(el, "value").strip().lower()
        if text not in ("true", "false"):
            raise self.imp.fail(el, f"expected true or false, got '{text}'")
        return text == "true"

    def string(self, name: str, default: str | None = None) -> str | None:
        el = self._take(name, {"string"})
        return default if el is None else self.imp.attr(el, "value")

    def color(self, name: str, default: float | None = None) -> tuple[float, float, float] | None:
        el = self._take(name, {"rgb", "srgb", "spectrum", "float"})
        if el is None:
            return None if default is None else (default, default, default)
        return self.imp.color(el)

    def point(self, name: str, default: tuple[float, float, float]) -> tuple[float, float, float]:
        el = self._take(name, {"point", "vector"})
        return default if el is None else self.imp.vector(el)

    def ior(self, name: str, default: str) -> float:
        el = self._take(name, {"float", "string"})
        if el is None:
            return DIELECTRICS[default]
        if el.tag == "float":
            value = self.imp.number(el)
            if value <= 0:
                raise self.imp.fail(el, f"an index of refraction must be positive, got {value:g}")
            return value
        text = self.imp.attr(el, "value").strip().lower()
        if text not in DIELECTRICS:
            raise self.imp.fail(el, f"unknown material '{text}' (known: {', '.join(DIELECTRICS)})")
        return DIELECTRICS[text]

    def transform(self, name: str = "to_world") -> transform.Matrix:
        el = self._take(name, {"transform"})
        return np.eye(4) if el is None else self.imp.transform(el)

    def finish(self, kind: str) -> None:
        """Rejects properties nobody read, except harmless ones (a warning)."""
        for name, el in self.values.items():
            if name in self.used:
                continue
            if name in _HARMLESS.get(kind, set()):
                self.imp.warn(el, f"'{name}' ignored")
                continue
            raise self.imp.fail(el, f"unsupported property '{name}' of {_describe(self.el)}")


class _Importer:
    def __init__(self, path: Path, label: str) -> None:
        self.path, self.label = path, label
        self.defaults: dict[str, str] = {}
        self.bsdfs: dict[str, Material] = {}
        self.warnings: list[str] = []
        self.version = 3

    # Messages.

    def fail(self, el: object, message: str) -> SceneError:
        return SceneError(f"{self.label}:{el.sourceline}: {_describe(el)}: {message}")

    def where(self, el: object) -> str:
        return f"{self.label}:{el.sourceline}: {_describe(el)}"

    def warn(self, el: object, message: str) -> None:
        self.warnings.append(f"{self.label}:{el.sourceline}: {_describe(el)}: {message}")

    # Attribute values.

    def attr(self, el: object, name: str, default: str | None = None) -> str:
        raw = el.get(name)
        if raw is None:
            if default is None:
                raise self.fail(el, f"missing attribute '{name}'")
            return default

        def substitute(m: re.Match) -> str:
            if m.group(1) not in self.defaults:
                raise self.fail(el, f"undefined parameter '${m.group(1)}' (no <default>)")
            return self.defaults[m.group(1)]

        return re.sub(r"\$(\w+)", substitute, raw)

    def floats(self, el: object, name: str, count: tuple[int, ...]) -> list[float]:
        text = self.attr(el, name)
        try:
            values = _numbers(text)
        except ValueError:
            raise self.fail(el, f"'{name}' must be numbers, got '{text}'") from None
        if len(values) not in count:
            want = " or ".join(str(c) for c in count)
            raise self.fail(el, f"'{name}' needs {want} numbers, got {len(values)}")
        if not all(math.isfinite(v) for v in values):
            raise self.fail(el, f"'{name}' must be finite, got '{text}'")
        return values

    def number(self, el: object, name: str = "value") -> float:
        return self.floats(el, name, (1,))[0]

    def xyz(self, el: object, default: float) -> list[float]:
        """x, y, z attributes (missing ones default) or one ``value`` of 3 numbers."""
        if el.get("value") is not None:
            return self.floats(el, "value", (3,))
        return [self.number(el, a) if el.get(a) is not None else default for a in "xyz"]

    def vector(self, el: object) -> tuple[float, float, float]:
        return tuple(self.xyz(el, 0.0))

    def color(self, el: object) -> tuple[float, float, float]:
        if el.tag == "spectrum" and ":" in self.attr(el, "value"):
            raise self.fail(el, "spectra with wavelengths are not supported (give one value)")
        values = self.floats(el, "value", (1, 3) if el.tag in ("rgb", "srgb") else (1,))
        if any(v < 0 for v in values):
            raise self.fail(el, "colour values must be >= 0")
        if el.tag == "srgb":
            values = [v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4 for v in values]
        return tuple(values * 3 if len(values) == 1 else values)

    def transform(self, el: object) -> transform.Matrix:
        steps = []
        for child in el:
            if not isinstance(child.tag, str):
                continue
            where = self.where(child)
            if child.tag == "translate":
                steps.append(transform.translate(self.xyz(child, 0.0), where))
            elif child.tag == "scale":
                if child.get("value") is not None:
                    values = self.floats(child, "value", (1, 3))
                    factor = values[0] if len(values) == 1 else values
                else:
                    factor = self.xyz(child, 1.0)
                steps.append(transform.scale(factor, where))
            elif child.tag == "rotate":
                angle = self.number(child, "angle")
                steps.append(transform.rotate(self.xyz(child, 0.0), angle, where))
            elif child.tag == "matrix":
                values = self.floats(child, "value", (9, 16))
                if len(values) == 9:
                    values = [*values[0:3], 0, *values[3:6], 0, *values[6:9], 0, 0, 0, 0, 1]
                steps.append(transform.from_rows(values, where))
            elif child.tag == "lookat":
                up = self.floats(child, "up", (3,)) if child.get("up") is not None else [0, 1, 0]
                origin = self.floats(child, "origin", (3,))
                target = self.floats(child, "target", (3,))
                steps.append(transform.lookat(origin, target, up, where))
            else:
                raise self.fail(child, "unknown transform step")
        return transform.compose(steps)

    # Plugins.

    def scene(self, root: object) -> Scene:
        if root.tag != "scene":
            raise self.fail(root, "the root element must be <scene>")
        version = root.get("version", "3")
        self.version = int(version.split(".")[0]) if version.split(".")[0].isdigit() else 3
        children = [c for c in root if isinstance(c.tag, str)]
        for child in children:
            if child.tag == "default":
                self.defaults[self.attr(child, "name")] = self.attr(child, "value")
        camera, lights, found = None, [], []
        integrator = None
        for child in children:
            tag = child.tag
            if tag == "default":
                continue
            if tag == "sensor":
                if camera is not None:
                    self.warn(child, "only the first sensor is used")
                    continue
                camera = self.sensor(child)
            elif tag == "bsdf":
                material = self.bsdf(child)
                self.bsdfs[material.name] = material
            elif tag == "shape":
                found.append(self.shape(child, lights))
            elif tag == "emitter":
                lights.append(self.emitter(child))
            elif tag == "integrator":
                integrator = child
            elif tag in ("sampler", "rfilter"):
                self.warn(child, "ignored")
            elif tag in ("texture", "medium", "include", "spectrum", "rgb", "float"):
                raise self.fail(child, f"<{tag}> is not supported")
            else:
                raise self.fail(child, "unknown element")
        if camera is None:
            raise SceneError(f"{self.label}: the scene has no <sensor>")
        if not lights:
            raise SceneError(f"{self.label}: the scene has no light (a point or area emitter)")
        shapes_ = [loaded for loaded in found if loaded is not None]  # None: an area light
        if not shapes_:
            raise SceneError(f"{self.label}: the scene has no shapes")
        materials = dict(self.bsdfs)
        if any(loaded.mesh.material == DEFAULT_MATERIAL for loaded in shapes_):
            materials[DEFAULT_MATERIAL] = Material(DEFAULT_MATERIAL, "diffuse")
        scene = Scene(
            [loaded.mesh for loaded in shapes_], materials, lights, camera, name=self.label
        )
        for loaded in shapes_:
            scene.skipped_triangles += loaded.skipped
            scene.warnings += loaded.warnings
        if integrator is not None:
            self.integrator(integrator, scene)
        scene.warnings = self.warnings + scene.warnings
        return scene

    def sensor(self, el: object) -> Camera:
        kind = self.attr(el, "type")
        if kind != "perspective":
            raise self.fail(el, f"sensor type '{kind}' is not supported (only perspective)")
        props = _Props(self, el)
        if "focal_length" in props:
            raise self.fail(props.values["focal_length"], "focal_length is not supported; give fov")
        fov = props.float("fov", 40.0)
        axis = props.string("fov_axis", "x")
        m = props.transform()
        props.finish("sensor")
        width, height = 768, 576  # Mitsuba's film defaults
        for child in props.objects:
            if child.tag == "film":
                width, height = self.film(child)
            elif child.tag in ("sampler", "rfilter"):
                self.warn(child, "ignored")
            else:
                raise self.fail(child, f"unexpected inside {_describe(el)}")
        if not 0 < fov < 180:
            raise self.fail(props.values.get("fov", el), f"fov must be in (0, 180), got {fov:g}")
        t = math.tan(math.radians(fov) / 2)
        scale = {
            "x": 1.0,
            "y": width / height,
            "diagonal": width / math.hypot(width, height),
            "smaller": 1.0 if width <= height else width / height,
            "larger": 1.0 if width >= height else width / height,
        }
        if axis not in scale:
            raise self.fail(props.values["fov_axis"], f"unknown fov_axis '{axis}'")
        fov_x = math.degrees(2 * math.atan(t * scale[axis]))
        if transform.is_mirroring(m):
            self.warn(el, "the sensor transform mirrors the image; the mirroring is ignored")
        origin = transform.apply_points(m, np.zeros((1, 3)))[0]
        forward = transform.apply_vectors(m, np.array([[0.0, 0.0, 1.0]]))[0]
        up = transform.apply_vectors(m, np.array([[0.0, 1.0, 0.0]]))[0]
        if not np.any(forward):
            raise self.fail(el, "the sensor transform is singular")
        target = origin + forward / np.linalg.norm(forward)
        camera = Camera(
            tuple(float(x) for x in origin),
            tuple(float(x) for x in target),
            tuple(float(x) for x in up),
            fov_x,
            width,
            height,
        )
        problem = camera.problem()
        if problem:
            raise self.fail(el, f"camera {problem[0]} {problem[1]}")
        return camera

    def film(self, el: object) -> tuple[int, int]:
        props = _Props(self, el)
        width = props.integer("width", 768, high=65536)
        height = props.integer("height", 576, high=65536)
        for name in ("crop_width", "crop_height", "crop_offset_x", "crop_offset_y"):
            if name in props:
                raise self.fail(props.values[name], "crop windows are not supported")
        props.finish("film")
        for child in props.objects:
            self.warn(child, "ignored")
        return width, height

    def material_name(self, el: object) -> str:
        return el.get("id") or f"{self.attr(el, 'type')}@{el.sourceline}"

    def bsdf(self, el: object) -> Material:
        kind = self.attr(el, "type")
        name = self.material_name(el)
        if name in self.bsdfs:
            raise self.fail(el, f"a bsdf with id '{name}' is already defined")
        props = _Props(self, el)
        if kind == "twosided":
            props.finish("bsdf")
            inner = [c for c in props.objects if c.tag == "bsdf"]
            if len(inner) != 1 or len(props.objects) != 1:
                raise self.fail(el, "twosided needs exactly one nested <bsdf> (one for both sides)")
            material = self.bsdf(inner[0])
            return dataclasses.replace(material, name=name)
        for child in props.objects:
            raise self.fail(
                child, f"unexpected inside {_describe(el)} (textures are not supported)"
            )
        if kind in ("roughconductor", "roughdielectric"):
            self.warn(el, f"{kind} is rendered as a smooth {kind[5:]} (roughness ignored)")
            props.used |= {"alpha", "alpha_u", "alpha_v", "distribution", "sample_visible"}
            kind = kind[5:]
        specular = props.color("specular_reflectance", 1.0)
        if kind == "diffuse":
            albedo = props.color("reflectance", 0.5)
            if max(albedo) > 1:
                raise self.fail(props.values["reflectance"], "reflectance above 1")
            props.finish("bsdf")
            return Material(name, "diffuse", albedo=albedo)
        if kind == "conductor":
            metal = props.string("material", PERFECT_MIRROR if self.version >= 3 else "Cu")
            eta, k = props.color("eta"), props.color("k")
            props.finish("bsdf")
            if eta is not None or k is not None:
                if eta is None or k is None:
                    raise self.fail(el, "a conductor needs both eta and k")
                if min(eta) <= 0:
                    raise self.fail(props.values["eta"], "eta must be positive")
                return Material(
                    name, "conductor", specular=specular, complex_ior=True, eta=eta, k=k
                )
            if metal == PERFECT_MIRROR:
                return Material(name, "conductor", specular=specular)
            if metal not in CONDUCTORS:
                known = ", ".join([*CONDUCTORS, PERFECT_MIRROR])
                where = props.values.get("material", el)
                raise self.fail(where, f"unknown conductor '{metal}' (known: {known})")
            eta, k = CONDUCTORS[metal]
            return Material(name, "conductor", specular=specular, complex_ior=True, eta=eta, k=k)
        if kind == "dielectric":
            int_ior = props.ior("int_ior", "bk7")
            ext_ior = props.ior("ext_ior", "air")
            transmittance = props.color("specular_transmittance", 1.0)
            if transmittance != (1.0, 1.0, 1.0):
                self.warn(el, "specular_transmittance ignored")
            props.finish("bsdf")
            return Material(name, "dielectric", specular=specular, int_ior=int_ior, ext_ior=ext_ior)
        raise self.fail(
            el, f"bsdf type '{kind}' is not supported (diffuse, conductor, dielectric, twosided)"
        )

    def shape(self, el: object, lights: list[PointLight]) -> meshes.Loaded | None:
        """A shape as a world-space mesh; None for an area light (turned into a point light)."""
        kind = self.attr(el, "type")
        props = _Props(self, el)
        m = props.transform()
        flip = props.boolean("flip_normals", False)
        tess = {
            k: props.integer(k, v, 3 if k == "segments" else 1)
            for k, v in _TESSELLATION.get(kind, {}).items()
        }
        skipped, warnings = 0, []
        if kind in ("obj", "ply"):
            name = props.string("filename")
            if name is None:
                raise self.fail(el, "missing the 'filename' property")
            path = self.path.parent / name
            label = str(Path(self.label).parent / name)
            if not path.is_file():
                raise self.fail(props.values["filename"], f"no such file '{label}'")
            loaded = meshes.load(path, label)
            mesh, skipped, warnings = loaded.mesh, loaded.skipped, loaded.warnings
            if props.boolean("face_normals", False):
                mesh = meshes.flat_shaded(mesh)
        elif kind == "rectangle":
            mesh = shapes.rectangle(tess["resolution"])
        elif kind == "disk":
            mesh = shapes.disk(tess["segments"], tess["rings"])
        elif kind == "sphere":
            mesh = shapes.sphere(tess["segments"], tess["rings"])
            center = props.point("center", (0.0, 0.0, 0.0))
            radius = props.float("radius", 1.0)
            m = m @ shapes.sphere_at(center, radius, self.where(el))
        elif kind == "cylinder":
            mesh = shapes.cylinder(tess["segments"], tess["rows"])
            p0 = props.point("p0", (0.0, 0.0, 0.0))
            p1 = props.point("p1", (0.0, 0.0, 1.0))
            radius = props.float("radius", 1.0)
            m = m @ shapes.cylinder_between(p0, p1, radius, self.where(el))
        else:
            raise self.fail(
                el,
                f"shape type '{kind}' is not supported "
                "(obj, ply, rectangle, disk, sphere, cylinder)",
            )
        props.finish("shape")
        if flip:
            mesh = mesh.flipped()
        mesh = mesh.transformed(m)

        material, emitter = DEFAULT_MATERIAL, None
        for child in props.objects:
            if child.tag == "bsdf":
                material = self.bsdf(child)
                self.bsdfs[material.name] = material
                material = material.name
            elif child.tag == "ref":
                ref = self.attr(child, "id")
                if ref not in self.bsdfs:
                    raise self.fail(child, f"unknown bsdf id '{ref}' (define it before use)")
                material = ref
            elif child.tag == "emitter":
                emitter = child
            else:
                raise self.fail(child, f"unexpected inside {_describe(el)}")
        if emitter is not None:
            lights.append(self.area_light(emitter, mesh))
            return None
        return meshes.Loaded(mesh.with_material(material), skipped, warnings)

    def area_light(self, el: object, mesh: Mesh) -> PointLight:
        kind = self.attr(el, "type")
        if kind != "area":
            raise self.fail(el, f"emitter type '{kind}' inside a shape is not supported")
        props = _Props(self, el)
        radiance = props.color("radiance", 1.0)
        props.finish("emitter")
        area = mesh.area()
        centre = mesh.centroid()
        at = ", ".join(f"{c:g}" for c in centre)
        self.warn(
            el,
            f"area light replaced by a point light at its centre ({at}) with intensity "
            f"radiance x area ({area:g}); the emitting shape is removed",
        )
        return PointLight(tuple(float(c) for c in centre), tuple(float(r) * area for r in radiance))

    def emitter(self, el: object) -> PointLight:
        kind = self.attr(el, "type")
        if kind == "area":
            raise self.fail(el, "an area emitter must be inside a <shape>")
        if kind != "point":
            raise self.fail(
                el, f"emitter type '{kind}' is not supported (point, or area in a shape)"
            )
        props = _Props(self, el)
        m = props.transform()
        position = np.asarray(props.point("position", (0.0, 0.0, 0.0)))
        intensity = props.color("intensity", 1.0)
        props.finish("emitter")
        world = transform.apply_points(m, position[None])[0]
        return PointLight(tuple(float(x) for x in world), intensity)

    def integrator(self, el: object, scene: Scene) -> None:
        kind = self.attr(el, "type")
        if kind != "specpoly":
            self.warn(el, f"integrator '{kind}' ignored (use type=\"specpoly\" to set chains)")
            return
        props = _Props(self, el)
        scene.dielectric_reflection = props.boolean("dielectric_reflection", False)
        text = props.string("chains")
        words = [w.strip() for w in text.split(",")] if text is not None else None
        default = max(len(w) for w in words) if words else 1
        scene.max_chain_length = props.integer("max_chain_length", default)
        props.finish("integrator")
        if words is not None:
            letters = available_letters(scene)
            for i, word in enumerate(words):
                problem = chain_problem(word, letters, scene.max_chain_length)
                if problem is None and word in words[:i]:
                    problem = f"'{word}' is listed twice"
                if problem:
                    raise self.fail(props.values["chains"], problem)
            scene.chains = words


def load_mitsuba(path: Path, label: str | None = None) -> Scene:
    """Loads a Mitsuba XML scene; mesh files are found relative to it.

    Args:
        path: the file.
        label: how messages name the file (default: the path as given).

    Raises:
        SceneError: with file, line and element.
    """
    from lxml import etree

    label = label if label is not None else str(path)
    if not path.is_file():
        raise SceneError(f"{label}: no such file")
    try:
        tree = etree.parse(str(path), etree.XMLParser(remove_comments=True, resolve_entities=False))
    except etree.XMLSyntaxError as error:
        raise SceneError(f"{label}:{error.lineno}: {error.msg}") from None
    return _Importer(path, label).scene(tree.getroot())
