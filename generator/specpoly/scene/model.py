"""The loaded scene: materials, triangle meshes, point lights and a pinhole camera.

Conventions the renderer relies on:

* Vertex normals are unit length, and every triangle's winding agrees with its vertex normals:
  (P1 - P0) x (P2 - P0) points to the same side as N0 + N1 + N2 (the solver's front side).
* A dielectric's normals point to the outside: ``ext_ior`` is in front of the normal, ``int_ior``
  behind it, so the solver's eta (index behind / index in front) is ``int_ior / ext_ior``.
* A conductor with ``complex_ior`` false is a perfect mirror (Fresnel factor 1, times
  ``specular``).
* An animated camera (``Scene.camera_path``) moves only its origin and target; ``up``, ``fov``
  and the image size stay those of ``Scene.camera``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from . import transform
from .errors import SceneError

RGB = tuple[float, float, float]
Vec3 = tuple[float, float, float]

MATERIAL_TYPES = ("diffuse", "conductor", "dielectric")
# Frames are written as PREFIX_0000 ... PREFIX_9999.
MAX_FRAME = 9999


@dataclass(frozen=True)
class Material:
    """A surface material; which fields matter depends on ``type``.

    Attributes:
        name: the key in ``Scene.materials``.
        type: "diffuse", "conductor" or "dielectric".
        albedo: diffuse reflectance per RGB channel.
        specular: conductor and dielectric: a scale on the Fresnel term.
        complex_ior: conductor: whether ``eta`` + i ``k`` is used (else a perfect mirror).
        eta: conductor: real part of the complex index per RGB channel.
        k: conductor: imaginary part (extinction) per RGB channel.
        int_ior: dielectric: the index behind the normal (inside).
        ext_ior: dielectric: the index in front of the normal (outside).
    """

    name: str
    type: str
    albedo: RGB = (0.5, 0.5, 0.5)
    specular: RGB = (1.0, 1.0, 1.0)
    complex_ior: bool = False
    eta: RGB = (0.0, 0.0, 0.0)
    k: RGB = (0.0, 0.0, 0.0)
    int_ior: float = 1.5
    ext_ior: float = 1.0

    def to_runtime(self) -> dict:
        """The material as plain Python values for the C++ binding."""
        return {
            "name": self.name,
            "type": self.type,
            "albedo": [float(x) for x in self.albedo],
            "specular": [float(x) for x in self.specular],
            "complex_ior": bool(self.complex_ior),
            "eta": [float(x) for x in self.eta],
            "k": [float(x) for x in self.k],
            "int_ior": float(self.int_ior),
            "ext_ior": float(self.ext_ior),
        }


@dataclass(frozen=True)
class PointLight:
    """An isotropic point light.

    Attributes:
        position: world position.
        intensity: radiant intensity per RGB channel, W/sr.
    """

    position: Vec3
    intensity: RGB


@dataclass(frozen=True)
class Camera:
    """A pinhole camera.

    Attributes:
        origin: the eye.
        target: a point the camera looks at (the image centre).
        up: a direction that appears upward in the image.
        fov: horizontal field of view in degrees, in (0, 180).
        width: image width in pixels.
        height: image height in pixels.
    """

    origin: Vec3
    target: Vec3
    up: Vec3
    fov: float = 40.0
    width: int = 256
    height: int = 256

    def to_runtime(self) -> dict:
        """The camera as plain Python values for the C++ binding."""
        return {
            "origin": [float(x) for x in self.origin],
            "target": [float(x) for x in self.target],
            "up": [float(x) for x in self.up],
            "fov": float(self.fov),
            "width": int(self.width),
            "height": int(self.height),
        }

    def problem(self) -> tuple[str, str] | None:
        """The first thing wrong with the camera as (field, message), or None."""
        values = [*self.origin, *self.target, *self.up, self.fov]
        if not all(math.isfinite(v) for v in values):
            for name in ("origin", "target", "up"):
                if not all(math.isfinite(v) for v in getattr(self, name)):
                    return name, "must be finite"
            return "fov", "must be finite"
        if not 0 < self.fov < 180:
            return "fov", f"must be in (0, 180) degrees, got {self.fov:g}"
        for name in ("width", "height"):
            if getattr(self, name) <= 0:
                return name, f"must be a positive number of pixels, got {getattr(self, name)}"
        view = np.subtract(self.target, self.origin)
        if not np.any(view):
            return "target", "is the same point as origin"
        up = np.asarray(self.up, dtype=np.float64)
        if not np.any(up):
            return "up", "is zero"
        sine = np.linalg.norm(np.cross(view, up)) / (np.linalg.norm(view) * np.linalg.norm(up))
        if sine < 1e-9:
            return "up", "is parallel to the viewing direction"
        return None


@dataclass(frozen=True)
class CameraKey:
    """Where an animated camera is at one frame.

    Attributes:
        frame: the frame number, in [0, MAX_FRAME].
        origin: the eye at that frame.
        target: the point at the image centre at that frame.
    """

    frame: int
    origin: Vec3
    target: Vec3


@dataclass(frozen=True)
class CameraPath:
    """A camera animation: keys at increasing frames, linearly interpolated between them.

    Before the first key and after the last one the camera holds still.

    Attributes:
        keys: at least one key, frames strictly increasing.
    """

    keys: tuple[CameraKey, ...]

    @property
    def first(self) -> int:
        """The first key's frame."""
        return self.keys[0].frame

    @property
    def last(self) -> int:
        """The last key's frame."""
        return self.keys[-1].frame

    def camera_at(self, camera: Camera, frame: int) -> Camera:
        """``camera`` moved to where the path has it at ``frame``."""
        keys = self.keys
        if frame <= keys[0].frame:
            origin, target = keys[0].origin, keys[0].target
        elif frame >= keys[-1].frame:
            origin, target = keys[-1].origin, keys[-1].target
        else:
            after = next(i for i, k in enumerate(keys) if k.frame >= frame)
            a, b = keys[after - 1], keys[after]
            t = (frame - a.frame) / (b.frame - a.frame)
            # (1 - t) a + t b is exact at both keys, so a key frame gets the key's camera.
            origin = tuple((1 - t) * x + t * y for x, y in zip(a.origin, b.origin))
            target = tuple((1 - t) * x + t * y for x, y in zip(a.target, b.target))
        return dataclasses.replace(camera, origin=origin, target=target)

    def problem(self, camera: Camera) -> tuple[str, str] | None:
        """The first thing wrong with the path as (field, message), or None.

        The field is relative to the path, e.g. ``[2].frame``; ``camera`` gives the up direction
        and field of view that every frame's camera shares.
        """
        if not self.keys:
            return "", "needs at least one key"
        previous = None
        for i, key in enumerate(self.keys):
            if isinstance(key.frame, bool) or not isinstance(key.frame, int):
                return f"[{i}].frame", f"expected an integer, got {key.frame!r}"
            if not 0 <= key.frame <= MAX_FRAME:
                return f"[{i}].frame", f"must be in [0, {MAX_FRAME}], got {key.frame}"
            if previous is not None and key.frame <= previous:
                return f"[{i}].frame", f"frames must increase, got {key.frame} after {previous}"
            previous = key.frame
            found = dataclasses.replace(camera, origin=key.origin, target=key.target).problem()
            if found:
                return f"[{i}].{found[0]}", found[1]
        # Interpolation can still pass the eye through the target or line the view up with
        # `up` between two good keys, so every frame in between is checked too.
        for i in range(1, len(self.keys)):
            for frame in range(self.keys[i - 1].frame + 1, self.keys[i].frame):
                found = self.camera_at(camera, frame).problem()
                if found:
                    return f"[{i}]", f"at frame {frame} the camera's {found[0]} {found[1]}"
        return None

    def transformed(self, point: Callable[[Vec3], Vec3]) -> CameraPath:
        """The path with every key's origin and target mapped by ``point``."""
        return CameraPath(
            tuple(CameraKey(k.frame, point(k.origin), point(k.target)) for k in self.keys)
        )


@dataclass
class Mesh:
    """One triangle mesh with one material.

    Attributes:
        positions: (V, 3) float64.
        normals: (V, 3) float64, unit vertex normals.
        triangles: (F, 3) int32 indices into the vertices, wound to agree with the normals.
        material: a key of ``Scene.materials``.
    """

    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray
    material: str = ""

    def areas(self) -> np.ndarray:
        """(F,) triangle areas."""
        p = self.positions[self.triangles]
        return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)

    def area(self) -> float:
        """Total surface area."""
        return float(self.areas().sum())

    def centroid(self) -> np.ndarray:
        """Area-weighted centre of the surface."""
        a = self.areas()
        centres = self.positions[self.triangles].mean(axis=1)
        return (centres * a[:, None]).sum(axis=0) / a.sum()

    def transformed(self, m: transform.Matrix) -> Mesh:
        """The mesh under an affine transform (normals by the inverse transpose)."""
        triangles = self.triangles[:, ::-1] if transform.is_mirroring(m) else self.triangles
        return Mesh(
            transform.apply_points(m, self.positions),
            transform.apply_normals(m, self.normals),
            np.ascontiguousarray(triangles),
            self.material,
        )

    def flipped(self) -> Mesh:
        """The same surface seen from the other side: normals negated, windings reversed."""
        return Mesh(
            self.positions,
            -self.normals,
            np.ascontiguousarray(self.triangles[:, ::-1]),
            self.material,
        )

    def with_material(self, material: str) -> Mesh:
        """The mesh with another material name."""
        return dataclasses.replace(self, material=material)


@dataclass
class Scene:
    """A loaded scene.

    Attributes:
        meshes: triangle meshes, each with a material name.
        materials: materials by name (may hold unused ones).
        lights: point lights.
        camera: the camera.
        max_chain_length: the longest specular chain to render.
        dielectric_reflection: whether dielectrics also reflect (adds R for them).
        chains: explicit chains to render, or None to derive them (see chains.py).
        skipped_triangles: zero-area triangles dropped while loading.
        warnings: things the loader changed or ignored, one line each.
        name: the file or built-in name the scene came from.
        camera_path: an animation of the camera, or None for a still camera. With a path,
            ``camera`` is the camera at the path's first frame.
    """

    meshes: list[Mesh]
    materials: dict[str, Material]
    lights: list[PointLight]
    camera: Camera
    max_chain_length: int = 1
    dielectric_reflection: bool = False
    chains: list[str] | None = None
    skipped_triangles: int = 0
    warnings: list[str] = field(default_factory=list)
    name: str = ""
    camera_path: CameraPath | None = None

    def triangle_count(self) -> int:
        """Number of triangles over all meshes."""
        return sum(len(m.triangles) for m in self.meshes)

    def used_materials(self) -> list[str]:
        """Names of the materials that have triangles, in order of first use."""
        names: list[str] = []
        for mesh in self.meshes:
            if len(mesh.triangles) and mesh.material not in names:
                names.append(mesh.material)
        return names

    def to_runtime(self) -> dict:
        """The scene flattened for the C++ renderer.

        Returns:
            ``positions`` (V, 3) float64, ``normals`` (V, 3) float64, ``triangles`` (F, 3) int32
            with global indices, ``material_of`` (F,) int32 into ``materials`` (the used ones, in
            order of first use), ``lights``, ``camera`` and ``chains`` (the required chains).
        """
        from .chains import required_chains  # chains.py reads Scene; imported late, no cycle

        used = self.used_materials()
        index = {name: i for i, name in enumerate(used)}
        positions, normals, triangles, material_of = [], [], [], []
        offset = 0
        for mesh in self.meshes:
            positions.append(mesh.positions)
            normals.append(mesh.normals)
            triangles.append(mesh.triangles.astype(np.int64) + offset)
            if len(mesh.triangles):
                material_of.append(np.full(len(mesh.triangles), index[mesh.material], np.int32))
            offset += len(mesh.positions)
        empty3 = np.zeros((0, 3))
        return {
            "positions": np.ascontiguousarray(np.concatenate([empty3, *positions])),
            "normals": np.ascontiguousarray(np.concatenate([empty3, *normals])),
            "triangles": np.concatenate([empty3.astype(np.int64), *triangles]).astype(np.int32),
            "material_of": np.concatenate([np.zeros(0, np.int32), *material_of]),
            "materials": [self.materials[name].to_runtime() for name in used],
            "lights": [
                {
                    "position": [float(x) for x in light.position],
                    "intensity": [float(x) for x in light.intensity],
                }
                for light in self.lights
            ],
            "camera": self.camera.to_runtime(),
            "chains": required_chains(self),
        }

    def frames(self) -> range:
        """The frames of the scene: those of its camera path, or frame 0 alone."""
        if self.camera_path is None:
            return range(1)
        return range(self.camera_path.first, self.camera_path.last + 1)

    def camera_at(self, frame: int) -> Camera:
        """The camera at ``frame`` (the still camera for every frame without a path)."""
        if self.camera_path is None:
            return self.camera
        return self.camera_path.camera_at(self.camera, frame)

    def at_frame(self, frame: int) -> Scene:
        """The still scene of one frame: its camera, and no path."""
        return dataclasses.replace(
            self, camera=self.camera_at(frame), camera_path=None, warnings=list(self.warnings)
        )

    def with_camera_path(self, keys: Sequence[CameraKey]) -> Scene:
        """The scene with an animated camera that starts at the first key.

        Raises:
            SceneError: naming the key and field, e.g. ``camera.path[1].frame``.
        """
        path = CameraPath(tuple(keys))
        problem = path.problem(self.camera)
        if problem:
            name, message = problem
            raise SceneError(f"{self.name}: camera.path{name}: {message}")
        return dataclasses.replace(
            self,
            camera=path.camera_at(self.camera, path.first),
            camera_path=path,
            warnings=list(self.warnings),
        )

    def with_resolution(self, width: int, height: int) -> Scene:
        """The scene rendered at another image size.

        Raises:
            SceneError: for a non-positive size.
        """
        if width <= 0 or height <= 0:
            raise SceneError(f"{self.name}: resolution must be positive, got {width}x{height}")
        camera = dataclasses.replace(self.camera, width=int(width), height=int(height))
        return dataclasses.replace(self, camera=camera, warnings=list(self.warnings))

    def transformed(self, m: transform.Matrix, scale_intensity: bool = True) -> Scene:
        """The whole scene under a similarity transform (meshes, lights and camera).

        Args:
            m: a 4x4 affine matrix; non-uniform scales distort the camera's view and are only
                meaningful for the geometry.
            scale_intensity: multiply light intensities by the squared linear scale so that the
                rendered image is unchanged (irradiance from a point light falls as 1/d^2).

        Returns:
            A new Scene.
        """
        transform.check(m, f"{self.name}: transform")
        linear_scale = abs(float(np.linalg.det(m[:3, :3]))) ** (1.0 / 3.0)
        factor = linear_scale**2 if scale_intensity else 1.0

        def point(p: Vec3) -> Vec3:
            return tuple(float(x) for x in transform.apply_points(m, np.array([p]))[0])

        def vector(v: Vec3) -> Vec3:
            return tuple(float(x) for x in transform.apply_vectors(m, np.array([v]))[0])

        lights = [
            PointLight(point(light.position), tuple(float(i) * factor for i in light.intensity))
            for light in self.lights
        ]
        c = self.camera
        camera = dataclasses.replace(
            c, origin=point(c.origin), target=point(c.target), up=vector(c.up)
        )
        return dataclasses.replace(
            self,
            meshes=[mesh.transformed(m) for mesh in self.meshes],
            lights=lights,
            camera=camera,
            camera_path=self.camera_path.transformed(point) if self.camera_path else None,
            warnings=list(self.warnings),
        )
