"""User meshes as configs: a folder, glob or file of meshes becomes configs placed the way the
catalogue places its test objects (flipped onto a side of its box, turned about z, offset on the
table, a goal drawn for the task), every draw seeded by `seed` and the mesh's content.

A config's id hashes the mesh's content, not its path or name, so the same file gives the same
configs from any folder. A mesh that cannot be read, sized or decomposed is skipped with the
reason, never ending the run.
"""
from __future__ import annotations

import functools
import glob
from pathlib import Path

import numpy as np

from vglb.errors import VglbError, check_float, check_int
from vglb.objects.catalogue import (CATALOGUE_SEED, FLIPS, START_RANGE, TASKS, Config, random_colour,
                                    resting_height, sample_goal)
from vglb.objects.materials import MATERIALS
from vglb.objects.mesh_import import (COACD_TIMEOUT_S, EXTENT_RANGE, MESH_SUFFIXES, content_hash, import_mesh,
                                      load_mesh)

MAX_POSES = 100
# The external real-object test set (`--meshes pybullet_data`): the object meshes that ship with
# pybullet_data, one file per object (the visual mesh where there are several), and 12 of its
# 1,000 procedural random objects (every 83rd). Never trained, tuned or selected on: `vglb train`
# refuses labels of these meshes (is_external_test_mesh).
EXTERNAL_TEST_SET = "pybullet_data"
PYBULLET_DATA_OBJECTS = (
    "duck.obj", "teddy2_VHACD_CHs.obj", "bunny.obj", "objects/mug.obj", "lego/lego.obj", "jenga/jenga.obj",
    "domino/domino.obj", "torus/torus_textured.obj", "soccerball.obj", "sphere_smooth.obj", "cube.obj",
    "toys/concave_box.obj", "toys/cylinder.obj", "toys/prism.obj", "toys/shape_sorter.obj",
    "tray/tray_textured.obj", "stone.obj",
) + tuple(f"random_urdfs/{i:03d}/{i:03d}.obj" for i in range(0, 1000, 83)[:12])


def _pybullet_data_files() -> list[Path]:
    import pybullet_data

    root = Path(pybullet_data.getDataPath())
    missing = [f for f in PYBULLET_DATA_OBJECTS if not (root / f).is_file()]
    if missing:
        raise VglbError(f"this pybullet_data ({root}) lacks {len(missing)} of the test meshes, e.g. {missing[0]}")
    return [root / f for f in PYBULLET_DATA_OBJECTS]


def is_external_test_mesh(sha1: str) -> bool:
    """Whether a mesh (by content_hash) is one of the external real-object test set's."""
    return sha1 in _external_hashes()


@functools.lru_cache(maxsize=1)
def _external_hashes() -> frozenset:
    return frozenset(content_hash(p) for p in _pybullet_data_files())


def mesh_files(spec) -> list[Path]:
    """The mesh files of `spec`: a directory (its mesh files, not recursive), a glob pattern
    (`**` recurses), one file, or "pybullet_data" (the external test set, in its order)."""
    spec = str(spec)
    path = Path(spec)
    if spec == EXTERNAL_TEST_SET and not path.exists():
        return _pybullet_data_files()
    if path.is_dir():
        files = [p for p in path.iterdir() if p.is_file() and p.suffix.lower() in MESH_SUFFIXES]
    elif path.is_file():
        if path.suffix.lower() not in MESH_SUFFIXES:
            raise VglbError(f"{spec} is not a mesh file: use one of {', '.join(MESH_SUFFIXES)}")
        files = [path]
    elif any(ch in spec for ch in "*?["):
        files = [Path(p) for p in glob.glob(spec, recursive=True)]
        files = [p for p in files if p.is_file() and p.suffix.lower() in MESH_SUFFIXES]
    else:
        raise VglbError(f"--meshes {spec}: no such file or directory, and not a glob pattern")
    if not files:
        raise VglbError(f"--meshes {spec}: no mesh files ({', '.join(MESH_SUFFIXES)}) found")
    return sorted(files)


def _size_range(size) -> tuple | None:
    """--size as (lo, hi): one number, or a range "LO:HI" / (lo, hi) drawn from per mesh."""
    if size is None:
        return None
    if isinstance(size, str):
        parts = size.split(":")
        try:
            size = tuple(float(x) for x in parts) if len(parts) == 2 else float(size)
        except ValueError:
            raise VglbError(f"--size must be a number or LO:HI (m), got {size!r}") from None
    lo, hi = (size, size) if np.ndim(size) == 0 else tuple(size)
    lo, hi = float(lo), float(hi)
    if not EXTENT_RANGE[0] <= lo <= hi <= EXTENT_RANGE[1]:
        raise VglbError(f"--size must be within {EXTENT_RANGE[0]:g} .. {EXTENT_RANGE[1]:g} m "
                        f"(a table-top object's largest side), low before high; got {size!r}")
    return lo, hi


def mesh_configs(task: str, spec, split: str = "test", size: float | None = None, scale=None,
                 mass: float | None = None, density: float | None = None, poses: int = 1, seed: int = 0,
                 material: str = "plastic", timeout: float = COACD_TIMEOUT_S) -> tuple[list[Config], list]:
    """`poses` configs per mesh of `spec` (see mesh_files, or a list of paths): sized so its largest
    side is `size` m (a number, or a range lo:hi drawn from per mesh), or scaled by `scale`
    (default 1: the file's units are metres); mass `mass`
    kg or `density` kg/m^3 (default mesh_import.DEFAULT_DENSITY). Returns (configs, skipped), skipped
    a list of (path, reason) for each mesh left out."""
    if task not in TASKS:
        raise VglbError(f"unknown task {task!r}; choose one of: {', '.join(TASKS)}")
    if size is not None and scale is not None:
        raise VglbError("give either --size or --scale, not both")
    if mass is not None and density is not None:
        raise VglbError("give either --mass or --density, not both")
    sizes = _size_range(size)
    if material not in MATERIALS:
        raise VglbError(f"unknown material {material!r}; choose one of: {', '.join(MATERIALS)}")
    check_int("--poses", poses, 1, MAX_POSES)
    check_int("--mesh-seed", seed, 0, 2**32 - 1)
    # each value once, here, rather than once per mesh as a reason to skip it
    if scale is not None:
        check_float("--scale", scale, 0.0, lo_open=True)
    if mass is not None:
        check_float("--mass", mass, 0.0, lo_open=True)
    if density is not None:
        check_float("--density", density, 0.0, lo_open=True)
    files = mesh_files(spec) if isinstance(spec, (str, Path)) else [Path(p) for p in spec]
    configs, skipped, seen = [], [], {}
    for path in files:
        try:
            digest = content_hash(path)
            if digest in seen:
                raise VglbError(f"the same content as {seen[digest]}")
            s = 1.0 if scale is None else scale
            if sizes is not None:
                verts, _ = load_mesh(path)
                want = np.random.default_rng([CATALOGUE_SEED, int(seed), int(digest[:8], 16)]).uniform(*sizes)
                s = float(want) / float((verts.max(0) - verts.min(0)).max())
            shape = import_mesh(path, scale=s, mass=mass, density=density, material=material, timeout=timeout,
                                hint_size=True)
        except VglbError as err:
            skipped.append((str(path), str(err)))
            continue
        seen[digest] = path
        mesh = {"sha1": digest, "name": path.name, "path": str(path.resolve()),
                "scale": [float(x) for x in np.broadcast_to(np.asarray(s, float), (3,))],
                "mass": None if mass is None else float(mass), "density": None if density is None else float(density),
                "material": material}
        for k in range(poses):
            key = [CATALOGUE_SEED, int(seed), int(digest[:8], 16), k]
            obj_rng, goal_rng = np.random.default_rng(key), np.random.default_rng(key + [TASKS.index(task) + 1])
            flip, yaw = str(obj_rng.choice(list(FLIPS))), float(obj_rng.uniform(0.0, 360.0))
            offset = tuple(float(x) for x in obj_rng.uniform(-START_RANGE, START_RANGE))
            rgba = random_colour(obj_rng)
            goal = sample_goal(task, offset, resting_height(shape.vertices, flip), goal_rng)
            configs.append(Config(task=task, split=split, category="custom", shape_seed=0, mesh_index=k, copy=0,
                                  rgba=rgba, flip=flip, yaw=yaw, start_offset=offset, goal=goal, mesh=mesh))
    return configs, skipped
