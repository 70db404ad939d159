"""Any user mesh (OBJ, STL, GLB, PLY, OFF) as an object: convex decomposition with CoACD, cached.

The decomposition depends only on the file's bytes and the CoACD settings, so it is cached
by their hash under the vglb cache; scale and mass are applied afterwards and cost nothing.

CoACD is C++ and aborts the whole process on some broken meshes (a failed assertion), so it
runs in a child process with a time limit: a crash or a hang becomes one clear VglbError.
"""
from __future__ import annotations

import hashlib
import json
import math
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.objects.shapes import ObjectShape, Part
from vglb.paths import atomic_path, cache_dir

MESH_SUFFIXES = (".obj", ".stl", ".glb", ".gltf", ".ply", ".off")
DEFAULT_DENSITY = 500.0  # kg/m^3, when no mass is given
COACD_THRESHOLD = 0.05
COACD_MAX_HULLS = 16

# What counts as a table-top object the Franka hand can act on (grasp or push).
# Size: the largest side of the scaled bounding box. Under 1 cm the object is smaller than the
# Panda's fingertips, which can neither pinch nor push it reliably (and a sub-millimetre mesh is
# almost always a mistake in units); over 0.5 m it is furniture, not a table-top object: centred
# at the workspace (0.5 m ahead of the base) it already spans 0.25 .. 0.75 m, close to the arm's
# 0.855 m reach and the table's far edge at 0.9 m.
EXTENT_RANGE = (0.01, 0.5)  # m
# Mass (given, or volume x density): from 1 g (a paper clip) to 3 kg, the Franka Panda's
# rated payload; anything heavier the arm cannot lift and a push would only stall it.
MASS_RANGE = (0.001, 3.0)  # kg
# Densest element (osmium). The convex pieces never undercount a mesh's volume, so no real
# object gets a higher density from mass / volume: above it the mass or scale is a mistake.
DENSITY_MAX = 22_600.0  # kg/m^3
# The most CPU time a decomposition may use before its child process is stopped (CPU, not wall
# time: the same meshes are skipped on a busy machine as on an idle one). Household meshes of up
# to ~100k triangles take seconds to two minutes (see MAX_FACES); one that takes 5 minutes needs simplifying.
COACD_TIMEOUT_S = 300.0
# What load_mesh refuses at once, before CoACD (and, for too many faces, before trimesh's full
# read): each of these used to cost minutes of CoACD before an error, or gave no usable object.
# Faces: CoACD 1.0.14 (COACD_THRESHOLD, COACD_MAX_HULLS, seed 0) on a closed (manifold) torus, which
# it decomposes as it is, on the 2-core development machine: 20k faces 31 CPU-s (35 s wall),
# 100k 115 CPU-s (108 s), 300k 213 CPU-s (286 s wall, the machine busy): a shape more involved
# than a torus at 300k reaches the COACD_TIMEOUT_S limit, and a 1.6M-face one failed after 743 s (issue 44).
# (A non-manifold mesh CoACD remeshes first, so its time hardly follows its faces: the pybullet
# bunny subdivided to 58k and to 231k faces took 76 CPU-s each.) Hulls at COACD_THRESHOLD need no
# such detail, so a mesh over 200k faces is refused at once with the advice to simplify it
# (import_mesh does not simplify a mesh itself): 200k leaves the torus ~165 CPU-s of the 300.
MAX_FACES = 200_000
# Flat: the mesh's thinnest side, along x, y and z or else along its principal axes (so a tilted
# sheet counts too), under this share of its largest side. A credit card (0.76 of 86 mm) is
# 0.009; a sheet of paper, 0.0003, is a surface with no volume to grasp or push.
FLAT_RATIO = 1e-3
# Degenerate faces: a triangle with zero area (within ZERO_AREA x the squared bounding-box
# diagonal: repeated or collinear corners). A few are harmless (CoACD ignores them); when more
# than this share of the triangles are, the file is broken (its vertices collapsed together by a
# failed unit conversion, quantisation or export) and what is left is not the object it was.
DEGENERATE_SHARE = 0.5
ZERO_AREA = 1e-12

# What the child process runs: "module:function", called as function(vertices, faces) -> hulls.
COACD_TARGET = "vglb.objects.mesh_import:coacd_parts"


class DecompositionTooLong(VglbError):
    """CoACD used up its CPU limit on a mesh (the same mesh does so again: remembered)."""


def content_hash(path) -> str:
    """The mesh file's identity: a hash of its bytes."""
    try:
        return hashlib.sha1(Path(path).read_bytes()).hexdigest()[:16]
    except OSError as err:
        raise VglbError(f"cannot read mesh {path}: {err.strerror or err}") from None


def import_mesh(path, scale=1.0, mass: float | None = None, density: float | None = None,
                rgba=(0.6, 0.6, 0.6, 1.0), material: str = "plastic",
                timeout: float = COACD_TIMEOUT_S, hint_size: bool = False) -> ObjectShape:
    """Load, decompose into convex pieces, scale (scalar or per axis) and give a mass (kg).

    The mesh's units are taken as metres. Mass, if given, overrides density. `material` (one of
    vglb.objects.materials.MATERIALS) sets every piece's friction. The scaled
    object must be a table-top object: largest side within EXTENT_RANGE, mass within MASS_RANGE,
    density at most DENSITY_MAX; anything else is a VglbError naming the value and the range.
    A fresh decomposition using more than `timeout` CPU seconds is stopped (a VglbError).
    `hint_size`: a size out of range names the --size flag (--meshes has it) as well as --scale."""
    path = Path(path)
    s = _scale(scale)
    if mass is not None:
        mass = _number(mass, "mass", "kg")
        if not MASS_RANGE[0] <= mass <= MASS_RANGE[1]:
            raise VglbError(f"mass must be within {_range(MASS_RANGE, 'kg')} (the Franka Panda's "
                            f"payload is 3 kg), got {mass:g} kg")
    if density is not None:
        density = _number(density, "density", "kg/m^3")
        if not 0 < density <= DENSITY_MAX:
            raise VglbError(f"density must be positive and at most {DENSITY_MAX:g} kg/m^3 (osmium), "
                            f"got {density:g} kg/m^3")
    hulls = _decomposition(path, scale, timeout=timeout, hint_size=hint_size)
    hulls = [h * s for h in hulls]
    _check_size(path, np.concatenate(hulls), scale, hint_size)
    volume = sum(_hull_volume(h) for h in hulls)
    if not (math.isfinite(volume) and volume > 0):
        raise VglbError(f"mesh {path} has no volume after decomposition ({volume:g} m^3): repair the mesh")
    if mass is not None:
        density = mass / volume
        if density > DENSITY_MAX:
            raise VglbError(f"mass {mass:g} kg in mesh {path}'s {volume:.3g} m^3 is a density of "
                            f"{density:.3g} kg/m^3, above the densest material ({DENSITY_MAX:g} kg/m^3): "
                            f"give a smaller mass or a larger scale")
    else:
        density = DEFAULT_DENSITY if density is None else density
        total = density * volume
        if not MASS_RANGE[0] <= total <= MASS_RANGE[1]:
            raise VglbError(f"mesh {path} scaled by {_fmt(scale)} weighs {total:.3g} kg at {density:g} kg/m^3, "
                            f"outside the allowed {_range(MASS_RANGE, 'kg')}: give a mass within it")
    shape = ObjectShape("custom", [Part(h, float(density), material=material) for h in hulls], tuple(rgba),
                        params=dict(path=str(path), scale=list(s), mass=density * volume))
    return shape.centred()


def _range(r, unit: str) -> str:
    return f"{r[0]:g} .. {r[1]:g} {unit}"


def _fmt(scale) -> str:
    try:
        return f"{float(scale):g}"
    except (TypeError, ValueError):
        return str([float(x) for x in np.ravel(scale)])


def _number(value, what: str, unit: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise VglbError(f"{what} must be a number ({unit}), got {value!r}") from None
    return x  # NaN and inf too: the caller's range check refuses them, naming its range


def _scale(scale) -> np.ndarray:
    try:
        s = np.broadcast_to(np.asarray(scale, float), (3,))
    except (TypeError, ValueError):
        raise VglbError(f"scale must be a number or three numbers (x, y, z), got {scale!r}") from None
    if not (np.all(np.isfinite(s)) and np.all(s > 0)):
        raise VglbError(f"scale must be positive and finite, got {_fmt(scale)}")
    return s


# The units mesh files are commonly in, as the scale that makes metres of them: the size hint
# tries them in this order for one that brings a mesh into EXTENT_RANGE (a mesh in millimetres
# read as metres is the usual mistake).
UNITS = (("metres", 1.0), ("millimetres", 0.001), ("centimetres", 0.01), ("inches", 0.0254))
# The largest side the hint proposes when no unit above brings the mesh into range.
HINT_SIZE = 0.1  # m


def _check_size(path: Path, scaled_vertices: np.ndarray, scale, hint_size: bool = False) -> None:
    """Refuse a scaled mesh whose largest side is outside EXTENT_RANGE, saying its measured extent
    and the --scale (and, with `hint_size`, the --size) that would bring it into range."""
    ext = scaled_vertices.max(0) - scaled_vertices.min(0)
    big = float(ext.max())
    lo, hi = EXTENT_RANGE
    if lo <= big <= hi:
        return
    s = np.broadcast_to(np.asarray(scale, float), (3,))
    own = ext / s  # the file's own extent, in its units
    said = (f"mesh {path} is {own[0]:.3g} x {own[1]:.3g} x {own[2]:.3g} in its file's units; scaled by "
            f"{_fmt(scale)} it is {big:.3g} m across, outside the allowed {_range(EXTENT_RANGE, 'm')} for a "
            f"table-top object")
    if not (big > 0 and math.isfinite(big)):
        raise VglbError(f"{said}: repair the mesh")
    if np.ndim(scale) != 0:  # per axis (the Python API only): say the factor to multiply it by
        f = HINT_SIZE / big
        raise VglbError(f"{said}: multiply the scale by {f:.3g} (scale {_fmt(s * f)}) to make it {HINT_SIZE:g} m "
                        f"across, or by any factor within {lo / big:.3g} .. {hi / big:.3g}")
    side = big / float(scale)  # the file's largest side, in its units
    unit = next(((name, u) for name, u in UNITS if lo <= side * u <= hi), None)
    if unit is not None:
        want, hint = side * unit[1], f"if its units are {unit[0]}, use --scale {unit[1]:g}"
    else:
        want = HINT_SIZE
        hint = f"--scale {want / side:.3g}"
    hint += (f" (it is then {want:.3g} m across), or any --scale within {lo / side:.3g} .. {hi / side:.3g}"
             + (f"; or --size {want:.3g} to set its largest side directly" if hint_size else ""))
    raise VglbError(f"{said}: {hint}")


def _decomposition(path: Path, scale=None, target=COACD_TARGET,
                   timeout: float = COACD_TIMEOUT_S, hint_size: bool = False) -> list[np.ndarray]:
    """The mesh's convex pieces (unscaled), from the cache or a fresh CoACD run in a child.

    `scale`, if given, is checked against the mesh's size before a fresh decomposition, so an
    absurd scale is refused at once rather than after minutes of CoACD."""
    if path.is_dir():
        raise VglbError(f"{path} is a directory, not a mesh file: give the mesh file inside it")
    if not path.is_file():
        raise VglbError(f"mesh file not found: {path}")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise VglbError(f"unsupported mesh format {path.suffix!r}: use one of {', '.join(MESH_SUFFIXES)}")
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise VglbError(f"cannot read mesh {path}: {err.strerror or err}") from None
    key = hashlib.sha1(raw + f"{COACD_THRESHOLD}-{COACD_MAX_HULLS}".encode()).hexdigest()[:16]
    cached = cache_dir("meshes") / f"{key}.npz"
    if cached.exists():
        with np.load(cached) as z:
            return [z[k] for k in sorted(z.files, key=lambda k: int(k[1:]))]
    # A mesh that used up a CPU limit at least this large is not decomposed again (minutes each
    # time: the pybullet_data test set's lego brick is read by every collection and evaluation).
    over = cache_dir("meshes") / f"{key}.over_limit.json"
    if over.exists():
        try:
            known = json.loads(over.read_text())
        except (OSError, ValueError):
            known = {}
        if known.get("cpu_limit_s", 0) >= timeout:
            said = known.get("message", f"CoACD used up its CPU limit on {path}")
            raise DecompositionTooLong(f"{said} (remembered from an earlier run: remove {over} to try again)")
    verts, faces = load_mesh(path)
    if scale is not None:
        _check_size(path, verts * np.broadcast_to(np.asarray(scale, float), (3,)), scale, hint_size)
    # Said on stderr, as CoACD takes seconds to minutes and prints nothing (a cached mesh: silent).
    print(f"vglb: decomposing {path.name} ({len(faces):,} faces) into convex parts with CoACD; this can take "
          f"minutes (the result is cached)", file=sys.stderr, flush=True)
    start = time.monotonic()
    try:
        hulls = _run_isolated(path, verts, faces, target, timeout)
    except DecompositionTooLong as err:
        with atomic_path(over) as tmp:
            Path(tmp).write_text(json.dumps({"cpu_limit_s": timeout, "message": str(err)}))
        raise
    hulls = [np.asarray(h, float) for h in hulls if len(h) >= 4]
    if not hulls:
        raise VglbError(f"convex decomposition of {path} produced no solid piece")
    print(f"vglb: decomposed {path.name} into {len(hulls)} convex part{'s' * (len(hulls) != 1)} in "
          f"{time.monotonic() - start:.1f} s", file=sys.stderr, flush=True)
    with atomic_path(cached) as tmp:  # a killed process never leaves a truncated cache entry
        np.savez(tmp, **{f"h{i}": h for i, h in enumerate(hulls)})
    return hulls


def coacd_parts(vertices: np.ndarray, faces: np.ndarray) -> list[np.ndarray]:
    """CoACD's convex pieces of a mesh, as vertex clouds. May abort the process: run it via
    _run_isolated."""
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(vertices, faces), threshold=COACD_THRESHOLD,
                            max_convex_hull=COACD_MAX_HULLS, seed=0)
    return [np.asarray(v, float) for v, _ in parts]


# The child: import the target by name, read the mesh, write the pieces. sys.path is the
# parent's, so a target defined anywhere the parent can import (a test module) is found. The
# limit is on its CPU time (RLIMIT_CPU: SIGXCPU), so whether a mesh is skipped does not depend on
# what else the machine runs; the parent's wall-clock backstop (WALL_BACKSTOP x the limit) ends a
# child that waits without computing, and the child's own alarm a little after it ends one whose
# parent was killed meanwhile.
WALL_BACKSTOP = 3.0

_CHILD = """
import importlib, json, math, signal, sys
limit = float(sys.argv[5])
try:
    import resource
    resource.setrlimit(resource.RLIMIT_CPU, (math.ceil(limit), math.ceil(limit) + 5))
except (ImportError, ValueError, OSError):
    pass
if hasattr(signal, "alarm"):
    signal.alarm(int(float(sys.argv[6])) + 10)
sys.path[:] = json.loads(sys.argv[4])
import numpy as np
module, _, name = sys.argv[1].partition(":")
fn = importlib.import_module(module)
for attr in name.split("."):
    fn = getattr(fn, attr)
with np.load(sys.argv[2]) as z:
    vertices, faces = z["vertices"], z["faces"]
hulls = fn(vertices, faces)
np.savez(sys.argv[3], **{f"h{i}": np.asarray(h, float) for i, h in enumerate(hulls)})
"""


def _run_isolated(path: Path, vertices: np.ndarray, faces: np.ndarray, target=COACD_TARGET,
                  timeout: float = COACD_TIMEOUT_S) -> list[np.ndarray]:
    """target(vertices, faces) -> list of (N, 3) arrays, run in a fresh Python process.

    `target` is "module:function" or a module-level function (a spawned child cannot see a
    monkeypatched attribute, so the function to run is named here). The child exiting on a signal
    or with an error, or using more than `timeout` CPU seconds (or WALL_BACKSTOP x `timeout` of
    wall time), is a VglbError naming `path`."""
    if callable(target):
        target = f"{target.__module__}:{target.__qualname__}"
    with tempfile.TemporaryDirectory(prefix="vglb-coacd-") as tmp:
        src, dst = Path(tmp) / "mesh.npz", Path(tmp) / "hulls.npz"
        np.savez(src, vertices=np.asarray(vertices, float), faces=np.asarray(faces, np.int64))
        wall = WALL_BACKSTOP * timeout + 5
        cmd = [sys.executable, "-c", _CHILD, target, str(src), str(dst), json.dumps(sys.path), str(timeout),
               str(wall)]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, errors="replace", timeout=wall)
        except subprocess.TimeoutExpired:
            raise VglbError(f"CoACD ran past {wall:g} s of wall time on {path} and was stopped; "
                            f"simplify the mesh (fewer triangles) or repair it") from None
        if hasattr(signal, "SIGXCPU") and done.returncode == -signal.SIGXCPU:
            raise DecompositionTooLong(f"CoACD ran past its {timeout:g} CPU-s limit on {path} and was stopped; "
                            f"simplify the mesh (fewer triangles) or repair it")
        if done.returncode != 0:
            rc = done.returncode
            if rc < 0:
                try:
                    what = f"signal {-rc}, {signal.Signals(-rc).name}"
                except ValueError:
                    what = f"signal {-rc}"
            else:
                what = f"exit code {rc}"
            lines = [ln.strip() for ln in done.stderr.splitlines() if ln.strip()]
            said = f" ({lines[-1][:200]})" if lines else ""
            raise VglbError(f"CoACD crashed ({what}) on {path}{said}; simplify or repair the mesh")
        if not dst.is_file():
            raise VglbError(f"CoACD returned no result on {path}; simplify or repair the mesh")
        with np.load(dst) as z:
            return [z[k] for k in sorted(z.files, key=lambda k: int(k[1:]))]


def load_mesh(path: Path):
    """(vertices, faces) of a mesh file, as trimesh reads it; a VglbError for what is not a mesh."""
    import trimesh

    # Too many faces is refused from the file's own header or face lines first: trimesh takes
    # ~20 s to read a 1.6M-face OBJ (twice, as below), the count under 0.1 s.
    _check_faces(path, _declared_faces(path))
    # Read twice: unprocessed, to see the file's own vertices (processing silently drops NaN and
    # inf ones, leaving a torn mesh), then processed exactly as before, so CoACD gets the same
    # input as it always has and the cached decompositions stay valid.
    try:
        raw = trimesh.load(path, process=False)
        if isinstance(raw, trimesh.PointCloud):
            raise VglbError(f"cannot read mesh {path}: no triangles found (only {len(raw.vertices)} "
                            f"loose vertices)")
        parts = raw.geometry.values() if isinstance(raw, trimesh.Scene) else [raw]
        clouds = [np.asarray(g.vertices, float) for g in parts if hasattr(g, "vertices")]
        raw_verts = np.concatenate(clouds) if clouds else np.zeros((0, 3))
        if not np.all(np.isfinite(raw_verts)):
            bad = int(np.sum(~np.all(np.isfinite(raw_verts), axis=1)))
            raise VglbError(f"mesh {path} has {bad} of {len(raw_verts)} vertices that are not finite "
                            f"(NaN or inf): repair the mesh")
        _check_faces(path, sum(len(g.faces) for g in parts if hasattr(g, "faces")))
        mesh = trimesh.load(path, force="mesh")
    except VglbError:
        raise
    except Exception as err:
        raise VglbError(f"cannot read mesh {path}: {err}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.vertices) == 0:
        raise VglbError(f"cannot read mesh {path}: no vertices found (empty, or not a mesh)")
    if len(mesh.faces) == 0:
        raise VglbError(f"cannot read mesh {path}: no triangles found (only {len(mesh.vertices)} loose vertices)")
    verts = np.asarray(mesh.vertices, float)
    if not np.all(np.isfinite(verts)):
        raise VglbError(f"mesh {path} has vertices that are not finite (NaN or inf): repair the mesh")
    faces = np.asarray(mesh.faces, np.int64)
    _check_solid(path, verts, faces)
    return verts, faces


def _check_faces(path: Path, n: int | None) -> None:
    """Refuse a mesh of more than MAX_FACES faces (n None: not known yet)."""
    if n is not None and n > MAX_FACES:
        raise VglbError(f"mesh {path} has {n:,} faces, over the limit of {MAX_FACES:,} that CoACD decomposes "
                        f"within its {COACD_TIMEOUT_S:g} CPU-s limit: simplify it first, to {MAX_FACES:,} faces "
                        f"or fewer (e.g. Blender's Decimate modifier, or fast_simplification.simplify)")


def _declared_faces(path: Path) -> int | None:
    """The number of faces a mesh file says it has, read cheaply from its bytes: an OBJ's face
    lines, an STL's triangle count, a PLY's or OFF's header; None for other formats or when the
    file does not say (trimesh's reading then decides)."""
    try:
        data = path.read_bytes()
    except OSError:
        return None  # trimesh's reading reports it
    suffix = path.suffix.lower()
    if suffix == ".obj":  # each face line is a face (a polygon is one or more triangles)
        return sum(data.count(b"\n" + tag) for tag in (b"f ", b"f\t")) + (data[:2] in (b"f ", b"f\t"))
    if suffix == ".stl":
        if data[:4096].lstrip()[:5].lower() == b"solid" and b"endfacet" in data[:4096]:
            return data.count(b"endfacet")
        if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
            return int.from_bytes(data[80:84], "little")
        return None
    if suffix == ".ply":
        end = data.find(b"end_header", 0, 65536)
        for line in data[:max(end, 0)].decode("ascii", "replace").split("\n"):
            words = line.split()
            if len(words) == 3 and words[:2] == ["element", "face"] and words[2].isdigit():
                return int(words[2])
        return None
    if suffix == ".off":
        words = [w for ln in data[:4096].decode("ascii", "replace").splitlines()
                 for w in ln.split("#")[0].split()]
        if words and words[0].upper().endswith("OFF") and len(words) >= 3 and words[2].isdigit():
            return int(words[2])
        return None
    return None


def _check_solid(path: Path, verts: np.ndarray, faces: np.ndarray) -> None:
    """Refuse a mesh that is flat (along any direction, not only x, y or z) or whose faces are
    mostly degenerate: CoACD would spend minutes on it and give no solid to grasp or push."""
    sides, where = verts.max(0) - verts.min(0), "in x, y and z"
    if sides.max() > 0 and sides.min() >= FLAT_RATIO * sides.max():  # not flat along x, y or z: tilted?
        centred = verts - verts.mean(0)
        try:
            axes = np.linalg.svd(centred, full_matrices=False)[2]
        except np.linalg.LinAlgError:
            axes = np.eye(3)
        along = centred @ axes.T
        sides = np.sort(np.pad(along.max(0) - along.min(0), (0, 3 - len(axes))))[::-1]  # < 3 vertices: flat
        where = "along its principal axes"
    if not sides.max() > 0 or sides.min() < FLAT_RATIO * sides.max():
        raise VglbError(f"mesh {path} is flat ({sides[0]:.3g} x {sides[1]:.3g} x {sides[2]:.3g} {where}, the "
                        f"thinnest under 1/{1 / FLAT_RATIO:g} of the largest), so it has no volume: give a solid "
                        f"mesh (a sheet needs a thickness)")
    diag2 = float(np.sum((verts.max(0) - verts.min(0)) ** 2))
    tri = verts[faces]
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)  # twice the area
    zero = int(np.count_nonzero(area2 <= 2 * ZERO_AREA * diag2))
    if zero > DEGENERATE_SHARE * len(faces):
        raise VglbError(f"mesh {path} has {zero:,} of its {len(faces):,} faces ({zero / len(faces):.0%}) with zero "
                        f"area, over the {DEGENERATE_SHARE:.0%} a usable mesh may have: its vertices have "
                        f"collapsed together; repair or re-export the mesh")


def _hull_volume(vertices: np.ndarray) -> float:
    from scipy.spatial import ConvexHull

    try:
        return float(ConvexHull(vertices).volume)
    except Exception as err:
        raise VglbError(f"a convex piece is degenerate (flat): {err}") from err
