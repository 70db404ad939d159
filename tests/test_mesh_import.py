"""User meshes: absurd sizes, masses and files are refused with one clear VglbError, and a
CoACD crash or hang in the child process is reported, not fatal."""
import hashlib
import os
import subprocess
import sys
import time

import numpy as np
import pytest

from vglb.errors import VglbError
from vglb.objects import mesh_import
from vglb.objects.mesh_import import import_mesh


# Targets for the decomposition child: module level, so the child imports them by name.
def _abort(vertices, faces):
    os.abort()  # what a failed C++ assertion in CoACD does


def _raise(vertices, faces):
    raise RuntimeError("no manifold here")


def _sleep(vertices, faces):
    time.sleep(60)


def _spin(vertices, faces):
    while True:
        pass


def _box_obj(path, size=(0.1, 0.1, 0.1)):
    import trimesh

    trimesh.creation.box(size).export(path)
    return path


def _obj_text(vertices, faces) -> str:
    return "\n".join([f"v {x} {y} {z}" for x, y, z in vertices]
                     + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]) + "\n"


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    """A 10 cm cube: a good mesh, decomposed once (into the session's test cache)."""
    return _box_obj(tmp_path_factory.mktemp("box") / "box.obj")


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VGLB_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_good_box_is_accepted(box):
    shape = import_mesh(box, scale=2.0, mass=0.5)
    assert np.allclose(shape.extents, 0.2, atol=0.005) and np.isclose(shape.params["mass"], 0.5)
    assert np.isclose(import_mesh(box).params["mass"], 0.5, rtol=0.05)  # 10 cm at 500 kg/m^3
    # The ends of the ranges are allowed: 1 cm .. 0.5 m across, 1 g .. 3 kg.
    assert np.isclose(import_mesh(box, scale=5.0, mass=3.0).extents.max(), 0.5)
    assert np.isclose(import_mesh(box, scale=(0.1, 1, 1), mass=0.001).extents.min(), 0.01)


@pytest.mark.parametrize("kwargs, message", [
    # Size after scaling: 1 cm .. 0.5 m across (mass given, so only the size check can refuse).
    (dict(scale=1e6, mass=0.3), r"1e\+05 m across, outside the allowed 0\.01 \.\. 0\.5 m.*scale within 0\.1 \.\. 5"),
    (dict(scale=6.0, mass=0.3), r"0\.6 m across, outside the allowed 0\.01 \.\. 0\.5 m"),
    (dict(scale=0.005, mass=0.3), r"0\.0005 m across, outside the allowed 0\.01 \.\. 0\.5 m"),
    (dict(scale=(1e-3, 1e-3, 1e-3), mass=0.3), r"0\.0001 m across, outside the allowed 0\.01 \.\. 0\.5 m"),
    # Scale itself.
    (dict(scale=0), "scale must be positive and finite, got 0"),
    (dict(scale=-1), "scale must be positive and finite, got -1"),
    (dict(scale=float("nan")), "scale must be positive and finite, got nan"),
    (dict(scale=float("inf")), "scale must be positive and finite, got inf"),
    (dict(scale=(1, 0, 1)), r"scale must be positive and finite, got \[1\.0, 0\.0, 1\.0\]"),
    (dict(scale=(1, 2)), "scale must be a number or three numbers"),
    (dict(scale="big"), "scale must be a number or three numbers"),
    # Given mass: 1 g .. 3 kg.
    (dict(mass=float("inf")), r"mass must be within 0\.001 \.\. 3 kg .*payload.*got inf kg"),
    (dict(mass=float("nan")), r"mass must be within 0\.001 \.\. 3 kg .*got nan kg"),
    (dict(mass=0), r"mass must be within 0\.001 \.\. 3 kg .*got 0 kg"),
    (dict(mass=-2), r"mass must be within 0\.001 \.\. 3 kg .*got -2 kg"),
    (dict(mass=10), r"mass must be within 0\.001 \.\. 3 kg .*got 10 kg"),
    (dict(mass=1e-4), r"mass must be within 0\.001 \.\. 3 kg .*got 0\.0001 kg"),
    (dict(mass="heavy"), "mass must be a number"),
    # Mass from volume x density: a 40 cm cube of 500 kg/m^3 is 32 kg; a 2 cm one of 100, 0.8 g.
    (dict(scale=4.0), r"scaled by 4 weighs 32 kg at 500 kg/m\^3, outside the allowed 0\.001 \.\. 3 kg"),
    (dict(scale=0.2, density=100), r"weighs 0\.0008 kg at 100 kg/m\^3, outside the allowed 0\.001 \.\. 3 kg"),
    # Density: given, or mass / volume (3 kg in a 1.5 cm cube is 8.9e5 kg/m^3).
    (dict(density=float("nan")), r"density must be positive and at most 22600 kg/m\^3.*got nan"),
    (dict(density=-1), r"density must be positive and at most 22600 kg/m\^3.*got -1"),
    (dict(density=1e5, scale=0.2), r"density must be positive and at most 22600 kg/m\^3.*got 100000"),
    (dict(scale=0.15, mass=3.0), r"density of 8\.89e\+05 kg/m\^3, above the densest material \(22600 kg/m\^3\)"),
])
def test_absurd_scale_mass_or_density_is_refused(box, kwargs, message):
    with pytest.raises(VglbError, match=message):
        import_mesh(box, **kwargs)


def test_absurd_scale_is_refused_before_decomposing(tmp_path, fresh_cache, monkeypatch):
    """An uncached mesh at scale 1e6 is refused at once, not after minutes of CoACD."""
    def no_coacd(*args, **kwargs):
        raise AssertionError("decomposed a mesh whose scale was already known to be absurd")

    monkeypatch.setattr(mesh_import, "_run_isolated", no_coacd)
    with pytest.raises(VglbError, match=r"1e\+05 m across"):
        import_mesh(_box_obj(tmp_path / "b.obj"), scale=1e6, mass=0.3)


def _bad_file(tmp_path, kind):
    import trimesh

    cube = trimesh.creation.box((0.1, 0.1, 0.1))
    v, f = np.array(cube.vertices), np.array(cube.faces)
    path = tmp_path / {"empty_stl": "m.stl", "garbage_ply": "m.ply", "garbage_glb": "m.glb",
                       "text": "m.txt"}.get(kind, "m.obj")
    if kind in ("nan", "inf", "neg_inf"):
        v[3] = {"nan": np.nan, "inf": np.inf, "neg_inf": -np.inf}[kind]
        path.write_text(_obj_text(v, f))
    elif kind == "no_faces":
        path.write_text(_obj_text(v, []))
    elif kind in ("empty_obj", "empty_stl"):
        path.write_bytes(b"")
    elif kind == "not_a_mesh":
        path.write_text("this is not a mesh\n")
    elif kind == "garbage_ply":
        path.write_text("hello\n")
    elif kind == "garbage_glb":
        path.write_bytes(np.random.default_rng(0).bytes(300))
    elif kind == "text":
        path.write_text(_obj_text(v, f))
    elif kind == "directory":
        path.mkdir()
    elif kind == "flat":
        v[:, 2] = 0.0
        path.write_text(_obj_text(v, f))
    return path


@pytest.mark.parametrize("kind, message", [
    ("nan", r"has 1 of 8 vertices that are not finite \(NaN or inf\)"),
    ("inf", r"has 1 of 8 vertices that are not finite \(NaN or inf\)"),
    ("neg_inf", r"has 1 of 8 vertices that are not finite \(NaN or inf\)"),
    ("no_faces", r"cannot read mesh .*no triangles found \(only 8 loose vertices\)"),
    ("empty_obj", r"cannot read mesh .*no vertices found"),
    ("empty_stl", r"cannot read mesh .*no vertices found"),
    ("not_a_mesh", r"cannot read mesh .*no vertices found"),
    ("garbage_ply", r"cannot read mesh .*m\.ply"),
    ("garbage_glb", r"cannot read mesh .*m\.glb"),
    ("text", r"unsupported mesh format '\.txt': use one of \.obj"),
    ("directory", r"m\.obj is a directory, not a mesh file"),
    ("missing", r"mesh file not found: .*m\.obj"),
    ("flat", r"is flat .*it has no volume"),
])
def test_bad_mesh_file_is_refused(tmp_path, fresh_cache, monkeypatch, kind, message):
    path = _bad_file(tmp_path, kind)
    # Refused on loading: CoACD never sees it (a torn NaN mesh once took it minutes).
    monkeypatch.setattr(mesh_import, "_run_isolated", lambda *a, **k: pytest.fail("decomposed"))
    with pytest.raises(VglbError, match=message):
        import_mesh(path)
    assert not list(fresh_cache.glob("meshes/*.npz"))  # nothing cached for a refused mesh


def test_decomposition_child_abort_is_an_error_not_a_dead_process(tmp_path, fresh_cache):
    path = _box_obj(tmp_path / "crash.obj")
    with pytest.raises(VglbError, match=r"CoACD crashed \(signal 6, SIGABRT\) on .*crash\.obj.*"
                                        r"simplify or repair the mesh"):
        mesh_import._decomposition(path, target=_abort)
    assert not list(fresh_cache.glob("meshes/*.npz"))  # a crash caches nothing
    # The same mesh, decomposed normally afterwards, works and is cached.
    assert len(mesh_import._decomposition(path)) == 1
    assert len(list(fresh_cache.glob("meshes/*.npz"))) == 1


def test_decomposition_child_error_and_timeout(tmp_path):
    v, f = np.zeros((4, 3)), np.zeros((1, 3), np.int64)
    with pytest.raises(VglbError, match=r"CoACD crashed \(exit code 1\) on m\.obj "
                                        r"\(RuntimeError: no manifold here\)"):
        mesh_import._run_isolated("m.obj", v, f, target=_raise)
    # The limit is CPU time: a busy child is stopped once it has used it, whatever else runs ...
    t = time.monotonic()
    with pytest.raises(VglbError, match=r"CoACD ran past its 1 CPU-s limit on m\.obj and was stopped"):
        mesh_import._run_isolated("m.obj", v, f, target=_spin, timeout=1)
    assert time.monotonic() - t < 15
    # ... and one that waits without computing, by the wall-clock backstop (3 x 1 s + 5 s).
    t = time.monotonic()
    with pytest.raises(VglbError, match=r"CoACD ran past 8 s of wall time on m\.obj and was stopped"):
        mesh_import._run_isolated("m.obj", v, f, target=_sleep, timeout=1)
    assert time.monotonic() - t < 20


def test_a_mesh_over_the_cpu_limit_is_remembered_not_decomposed_again(tmp_path, fresh_cache):
    path = _box_obj(tmp_path / "slow.obj")
    with pytest.raises(mesh_import.DecompositionTooLong, match="1 CPU-s limit"):
        mesh_import._decomposition(path, target=_spin, timeout=1)
    t = time.monotonic()
    with pytest.raises(mesh_import.DecompositionTooLong, match="remembered from an earlier run"):
        mesh_import._decomposition(path, target=_spin, timeout=1)
    assert time.monotonic() - t < 0.5  # no child ran
    # A larger limit tries again; the real decomposition, once it succeeds, is cached as always.
    assert len(mesh_import._decomposition(path, timeout=10)) == 1
    assert len(list(fresh_cache.glob("meshes/*.npz"))) == 1


def test_child_decomposition_equals_in_process(tmp_path):
    """Isolation changes nothing: the child's pieces are CoACD's, bit for bit."""
    import trimesh

    a = trimesh.creation.box((0.12, 0.04, 0.04))
    b = trimesh.creation.box((0.04, 0.04, 0.10))
    b.apply_translation((0.04, 0, 0.07))
    path = tmp_path / "ell.obj"
    trimesh.util.concatenate([a, b]).export(path)
    v, f = mesh_import.load_mesh(path)
    child = mesh_import._run_isolated(path, v, f)
    here = mesh_import.coacd_parts(v, f)
    assert len(child) == len(here) >= 2
    assert all(np.array_equal(c, h) for c, h in zip(child, here))


def test_existing_cache_entries_still_read(tmp_path, fresh_cache, monkeypatch):
    """The cache key and format are as before: an entry written by the old code is used as is."""
    path = _box_obj(tmp_path / "b.obj")
    key = hashlib.sha1(path.read_bytes() + b"0.05-16").hexdigest()[:16]
    hull = np.array([[x, y, z] for x in (-.05, .05) for y in (-.03, .03) for z in (-.02, .02)])
    (fresh_cache / "meshes").mkdir(parents=True)
    np.savez(fresh_cache / "meshes" / f"{key}.npz", h0=hull)
    monkeypatch.setattr(mesh_import, "_run_isolated", lambda *a, **k: pytest.fail("not cached"))
    assert np.allclose(import_mesh(path, mass=0.2).extents, [0.1, 0.06, 0.04])


@pytest.mark.parametrize("flags, message", [
    (["--scale", "1e6"], "m across, outside the allowed 0.01 .. 0.5 m"),
    (["--mass", "10"], "mass must be within 0.001 .. 3 kg"),  # finite: inf may be refused by the parser
])
def test_cli_refuses_absurd_mesh_in_one_line(box, tmp_path, flags, message):
    out = subprocess.run([sys.executable, "-m", "vglb.cli", "render", "--mesh", str(box), *flags,
                          "--out", str(tmp_path / "x.png")], capture_output=True, text=True)
    assert out.returncode == 2, out.stderr
    assert out.stderr.strip().count("\n") == 0 and message in out.stderr
    assert not (tmp_path / "x.png").exists()
