"""Any user mesh (OBJ, STL, GLB, PLY, OFF) as an object: convex decomposition with CoACD, cached.

The decomposition depends only on the file's bytes and the CoACD settings, so it is cached
by their hash under the vglb cache; scale and mass are applied afterwards and cost nothing.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.objects.shapes import ObjectShape, Part
from vglb.paths import atomic_path, cache_dir

MESH_SUFFIXES = (".obj", ".stl", ".glb", ".gltf", ".ply", ".off")
DEFAULT_DENSITY = 500.0  # kg/m^3, when no mass is given
COACD_THRESHOLD = 0.05
COACD_MAX_HULLS = 16


def import_mesh(path, scale=1.0, mass: float | None = None, density: float | None = None,
                rgba=(0.6, 0.6, 0.6, 1.0)) -> ObjectShape:
    """Load, decompose into convex pieces, scale (scalar or per axis) and give a mass (kg).

    The mesh's units are taken as metres. Mass, if given, overrides density."""
    path = Path(path)
    s = np.broadcast_to(np.asarray(scale, float), (3,))
    if np.any(s <= 0) or not np.all(np.isfinite(s)):
        raise VglbError(f"scale must be positive, got {scale}")
    if mass is not None and not mass > 0:
        raise VglbError(f"mass must be positive (kg), got {mass}")
    if density is not None and not density > 0:
        raise VglbError(f"density must be positive (kg/m^3), got {density}")
    hulls = _decomposition(path)
    hulls = [h * s for h in hulls]
    volume = sum(_hull_volume(h) for h in hulls)
    if mass is not None:
        density = mass / volume
    density = DEFAULT_DENSITY if density is None else density
    shape = ObjectShape("custom", [Part(h, float(density)) for h in hulls], tuple(rgba),
                        params=dict(path=str(path), scale=list(s), mass=density * volume))
    return shape.centred()


def _decomposition(path: Path) -> list[np.ndarray]:
    if not path.is_file():
        raise VglbError(f"mesh file not found: {path}")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise VglbError(f"unsupported mesh format {path.suffix!r}: use one of {', '.join(MESH_SUFFIXES)}")
    raw = path.read_bytes()
    key = hashlib.sha1(raw + f"{COACD_THRESHOLD}-{COACD_MAX_HULLS}".encode()).hexdigest()[:16]
    cached = cache_dir("meshes") / f"{key}.npz"
    if cached.exists():
        with np.load(cached) as z:
            return [z[k] for k in sorted(z.files, key=lambda k: int(k[1:]))]
    verts, faces = _load(path)
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(verts, faces), threshold=COACD_THRESHOLD,
                            max_convex_hull=COACD_MAX_HULLS, seed=0)
    hulls = [np.asarray(v, float) for v, _ in parts if len(v) >= 4]
    if not hulls:
        raise VglbError(f"convex decomposition of {path} produced no solid piece")
    with atomic_path(cached) as tmp:  # a killed process never leaves a truncated cache entry
        np.savez(tmp, **{f"h{i}": h for i, h in enumerate(hulls)})
    return hulls


def _load(path: Path):
    import trimesh

    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as err:
        raise VglbError(f"cannot read mesh {path}: {err}") from err
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise VglbError(f"cannot read mesh {path}: no triangles found")
    verts = np.asarray(mesh.vertices, float)
    if not np.all(np.isfinite(verts)):
        raise VglbError(f"cannot read mesh {path}: non-finite vertices")
    ext = verts.max(0) - verts.min(0)
    if np.min(ext) <= 0:
        raise VglbError(f"mesh {path} is flat (extents {ext.tolist()} m): it has no volume")
    return verts, np.asarray(mesh.faces, np.int64)


def _hull_volume(vertices: np.ndarray) -> float:
    from scipy.spatial import ConvexHull

    try:
        return float(ConvexHull(vertices).volume)
    except Exception as err:
        raise VglbError(f"a convex piece is degenerate (flat): {err}") from err
