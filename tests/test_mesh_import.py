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


# Hopeless meshes (issue 44): refused at once, before CoACD (which once spent 743 s on a
# 1.6M-face mesh before failing, and accepted a mesh with no volume).
def _no_coacd(*args, **kwargs):
    pytest.fail("CoACD was run on a mesh that should have been refused before it")


def _hopeless(tmp_path, kind):
    import trimesh

    if kind == "flat_quad":  # a 20 x 10 cm sheet: zero volume, zero extent in z
        path = tmp_path / "quad.obj"
        trimesh.Trimesh([[0, 0, 0], [0.2, 0, 0], [0.2, 0.1, 0], [0, 0.1, 0]], [[0, 1, 2], [0, 2, 3]]).export(path)
    elif kind == "tilted_sheet":  # the same sheet turned: no axis has zero extent, yet it is flat
        path = tmp_path / "tilted.stl"
        sheet = trimesh.Trimesh([[0, 0, 0], [0.2, 0, 0], [0.2, 0.1, 0], [0, 0.1, 0]], [[0, 1, 2], [0, 2, 3]])
        sheet.apply_transform(trimesh.transformations.rotation_matrix(0.7, [1, 1, 1]))
        sheet.export(path)
    elif kind == "paper_thin":  # a closed box 10 um thick on 10 cm: 1/10,000 of its largest side
        path = tmp_path / "thin.ply"
        trimesh.creation.box((0.1, 0.05, 1e-5)).export(path)
    elif kind == "nan":
        cube = trimesh.creation.box((0.1, 0.1, 0.1))
        v = np.array(cube.vertices)
        v[2] = np.nan
        path = tmp_path / "nan.obj"
        path.write_text(_obj_text(v, cube.faces))
    elif kind == "degenerate":  # a good cube's 12 faces and 13 with a corner repeated: 52% zero area
        cube = trimesh.creation.box((0.1, 0.1, 0.1))
        path = tmp_path / "collapsed.obj"
        path.write_text(_obj_text(cube.vertices, np.vstack([cube.faces, [[k % 8, k % 8, (k + 1) % 8]
                                                                          for k in range(13)]])))
    elif kind == "too_many_faces":  # 320 faces, over the limit the tests set (MAX_FACES 100)
        path = tmp_path / "dense.obj"
        trimesh.creation.icosphere(subdivisions=2, radius=0.05).export(path)
    return path


@pytest.mark.parametrize("kind, message", [
    ("flat_quad", r"quad\.obj is flat \(0\.2 x 0\.1 x 0 in x, y and z, the thinnest under 1/1000 of the "
                  r"largest\), so it has no volume"),
    ("tilted_sheet", r"tilted\.stl is flat \(0\.2 x 0\.1 x \S+ along its principal axes,"),
    ("paper_thin", r"thin\.ply is flat \(0\.1 x 0\.05 x 1e-05 in x, y and z,"),
    ("nan", r"nan\.obj has 1 of 8 vertices that are not finite \(NaN or inf\)"),
    ("degenerate", r"collapsed\.obj has 13 of its 25 faces \(52%\) with zero area, over the 50% a usable mesh "
                   r"may have"),
    ("too_many_faces", r"dense\.obj has 320 faces, over the limit of 100 .*simplify it first"),
])
def test_a_hopeless_mesh_is_refused_at_once_before_coacd(tmp_path, fresh_cache, monkeypatch, kind, message):
    path = _hopeless(tmp_path, kind)
    monkeypatch.setattr(mesh_import, "MAX_FACES", 100)
    monkeypatch.setattr(mesh_import, "_run_isolated", _no_coacd)
    t = time.monotonic()
    with pytest.raises(VglbError, match=message) as err:
        import_mesh(path)
    assert time.monotonic() - t < 1.0
    assert "\n" not in str(err.value) and str(path) in str(err.value)
    with pytest.raises(VglbError, match=message):  # the --size path reads the mesh through load_mesh too
        mesh_import.load_mesh(path)
    assert not list(fresh_cache.glob("meshes/*"))


def test_the_guards_edges_pass_what_is_usable(tmp_path, monkeypatch):
    """Just inside each limit is accepted: the face count at the limit, a card-thin plate (1/100
    of its side), a mesh with just under half of its faces degenerate."""
    import trimesh

    monkeypatch.setattr(mesh_import, "MAX_FACES", 320)
    sphere = tmp_path / "sphere.obj"
    trimesh.creation.icosphere(subdivisions=2, radius=0.05).export(sphere)
    assert len(mesh_import.load_mesh(sphere)[1]) == 320
    card = tmp_path / "card.obj"
    trimesh.creation.box((0.1, 0.05, 0.001)).export(card)
    mesh_import.load_mesh(card)
    cube = trimesh.creation.box((0.1, 0.1, 0.1))
    some = tmp_path / "some_degenerate.obj"
    some.write_text(_obj_text(cube.vertices, np.vstack([cube.faces, [[k % 8, k % 8, (k + 1) % 8]
                                                                     for k in range(12)]])))
    assert len(mesh_import.load_mesh(some)[1]) == 24  # 12 of 24 degenerate: 50%, not over it


@pytest.mark.parametrize("suffix", [".obj", ".stl", ".ply", ".off", ".glb"])
def test_too_many_faces_is_counted_before_the_mesh_is_read(tmp_path, monkeypatch, suffix):
    """OBJ, STL, PLY and OFF say their face count in their bytes: refused without trimesh reading
    the file (20 s for a 1.6M-face OBJ); a GLB is counted once read, before anything else."""
    import trimesh

    path = tmp_path / f"dense{suffix}"
    trimesh.creation.icosphere(subdivisions=2, radius=0.05).export(path)
    monkeypatch.setattr(mesh_import, "MAX_FACES", 319)
    monkeypatch.setattr(mesh_import, "_run_isolated", _no_coacd)
    if suffix != ".glb":
        monkeypatch.setattr(trimesh, "load", lambda *a, **k: pytest.fail("read a mesh known to be too large"))
    with pytest.raises(VglbError, match=rf"dense\{suffix} has 320 faces, over the limit of 319 that CoACD "
                                        rf"decomposes within its 300 CPU-s limit: simplify it first"):
        import_mesh(path)


def test_a_mesh_over_the_real_face_limit_is_refused_at_once(tmp_path, monkeypatch):
    """The shipped limit, no patching: a 327,680-triangle binary STL is refused in well under a second."""
    n = 327_680
    assert n > mesh_import.MAX_FACES
    tris = np.zeros(n, dtype=[("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    tris["v"] = np.random.default_rng(0).uniform(0, 0.1, (n, 3, 3))
    path = tmp_path / "scan.stl"
    path.write_bytes(b"\0" * 80 + np.uint32(n).tobytes() + tris.tobytes())
    monkeypatch.setattr(mesh_import, "_run_isolated", _no_coacd)
    t = time.monotonic()
    with pytest.raises(VglbError, match=rf"scan\.stl has 327,680 faces, over the limit of "
                                        rf"{mesh_import.MAX_FACES:,}"):
        import_mesh(path)
    assert time.monotonic() - t < 1.0


def test_a_fresh_decomposition_says_so_on_stderr_and_a_cached_one_is_silent(tmp_path, fresh_cache, capfd):
    import re

    path = _box_obj(tmp_path / "plain.obj")
    import_mesh(path, mass=0.2)
    lines = capfd.readouterr().err.splitlines()
    assert len(lines) == 2, lines
    assert lines[0] == ("vglb: decomposing plain.obj (12 faces) into convex parts with CoACD; this can take "
                        "minutes (the result is cached)")
    assert re.fullmatch(r"vglb: decomposed plain\.obj into 1 convex part in \d+\.\d s", lines[1]), lines[1]
    import_mesh(path, mass=0.2)
    assert capfd.readouterr().err == ""


def test_a_mesh_in_millimetres_is_told_the_scale_and_size_that_fit(tmp_path, monkeypatch):
    from vglb.objects.user_meshes import mesh_configs

    path = _box_obj(tmp_path / "mm.stl", (120, 80, 40))  # a 12 cm box, in millimetres
    with monkeypatch.context() as m:
        m.setattr(mesh_import, "_run_isolated", _no_coacd)
        with pytest.raises(VglbError) as err:
            import_mesh(path)
        assert str(err.value).endswith(
            "mm.stl is 120 x 80 x 40 in its file's units; scaled by 1 it is 120 m across, outside the allowed "
            "0.01 .. 0.5 m for a table-top object: if its units are millimetres, use --scale 0.001 (it is then "
            "0.12 m across), or any --scale within 8.33e-05 .. 0.00417")  # render has no --size for a mesh
        configs, skipped = mesh_configs("grasp", path)
        assert not configs and skipped[0][1].endswith("; or --size 0.12 to set its largest side directly")
    # What the hint names works.
    assert np.allclose(import_mesh(path, scale=0.001).extents, [0.12, 0.08, 0.04], atol=1e-3)
    assert np.isclose(mesh_configs("grasp", path, size=0.12)[0][0].shape().extents.max(), 0.12)


@pytest.mark.parametrize("size", [(2e5, 1e5, 1e5), (1e-4, 1e-4, 5e-5)])
def test_a_mesh_no_unit_fits_is_told_a_scale_that_does(tmp_path, monkeypatch, size):
    import re

    path = _box_obj(tmp_path / "odd.obj", size)
    monkeypatch.setattr(mesh_import, "_run_isolated", _no_coacd)
    with pytest.raises(VglbError, match=r"--scale \S+ \(it is then 0\.1 m across\)") as err:
        import_mesh(path, mass=0.2)
    assert "if its units are" not in str(err.value)
    scale = float(re.search(r"--scale (\S+) \(it is then", str(err.value)).group(1))
    verts, _ = mesh_import.load_mesh(path)
    mesh_import._check_size(path, verts * scale, scale)  # in range: no error
    assert np.isclose((verts * scale).max(0) - (verts * scale).min(0), np.array(size) / max(size) * 0.1,
                      rtol=0.01).all()


@pytest.mark.parametrize("kind", ["flat_quad", "nan", "degenerate", "too_many_faces"])
def test_cli_refuses_a_hopeless_mesh_in_one_line_and_writes_nothing(tmp_path, fresh_cache, monkeypatch, capsys,
                                                                   kind):
    from vglb import cli

    bad = _hopeless(tmp_path, kind)
    monkeypatch.setattr(mesh_import, "MAX_FACES", 100)
    monkeypatch.setattr(mesh_import, "_run_isolated", _no_coacd)
    rc = cli.main(["render", "--task", "grasp", "--mesh", str(bad), "--out", str(tmp_path / "x.png")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and err.startswith(f"vglb: error: mesh {bad} "), err
    assert not (tmp_path / "x.png").exists()
