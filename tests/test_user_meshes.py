"""User meshes as configs (vglb.objects.user_meshes): ids that follow the mesh's content, meshes
that fail skipped with their reason, and a changed file refused."""
import shutil

import numpy as np

import pytest

from vglb.errors import VglbError
from vglb.objects import mesh_import
from vglb.objects.catalogue import Config, FLIPS
from vglb.objects.user_meshes import mesh_configs, mesh_files


def _box(path, size=(0.05, 0.04, 0.03)):
    import trimesh

    trimesh.creation.box(size).export(path)
    return path


def test_a_user_meshs_config_ids_follow_its_content_not_its_folder_or_name(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    _box(tmp_path / "a" / "box.obj")
    shutil.copy(tmp_path / "a" / "box.obj", tmp_path / "b" / "renamed.obj")
    _box(tmp_path / "b" / "other.obj", (0.06, 0.04, 0.03))
    (tmp_path / "b" / "notes.txt").write_text("not a mesh")
    a, skipped_a = mesh_configs("grasp", tmp_path / "a", size=0.08, poses=3)
    b, skipped_b = mesh_configs("grasp", str(tmp_path / "b" / "*.obj"), size=0.08, poses=3)
    assert not skipped_a and not skipped_b and [p.name for p in mesh_files(tmp_path / "b")] == ["other.obj", "renamed.obj"]
    assert [c.id for c in a] == [c.id for c in b if c.mesh["name"] == "renamed.obj"]
    assert len({c.id for c in a + b}) == 6  # poses differ, and so does the other box
    assert len({(c.flip, c.yaw) for c in a}) == 3 and all(c.flip in FLIPS and c.category == "custom" for c in a)
    again = Config.from_dict(a[0].to_dict())
    assert again.id == a[0].id and again.shape().extents.max() == pytest.approx(0.08, rel=1e-6)
    assert mesh_configs("grasp", tmp_path / "a", size=0.08, poses=3, seed=1)[0][0].id != a[0].id
    assert mesh_configs("push", tmp_path / "a", size=0.08, poses=3)[0][0].goal[2] < a[0].goal[2]  # on the table


def test_a_mesh_that_fails_to_decompose_is_skipped_with_its_reason(tmp_path, monkeypatch):
    monkeypatch.setenv("VGLB_CACHE", str(tmp_path / "cache"))  # decompose afresh
    _box(tmp_path / "good.obj")
    _box(tmp_path / "bad.obj", (0.07, 0.04, 0.03))
    real = mesh_import._run_isolated

    def crash_on_bad(path, *args, **kwargs):
        if path.name == "bad.obj":
            raise VglbError(f"CoACD crashed (signal 6, SIGABRT) on {path}; simplify or repair the mesh")
        return real(path, *args, **kwargs)

    monkeypatch.setattr(mesh_import, "_run_isolated", crash_on_bad)
    configs, skipped = mesh_configs("grasp", tmp_path, poses=2)
    assert [c.mesh["name"] for c in configs] == ["good.obj", "good.obj"]
    assert len(skipped) == 1 and skipped[0][0].endswith("bad.obj") and "CoACD crashed" in skipped[0][1]


def test_a_user_mesh_config_refuses_a_changed_file_and_bad_options(tmp_path):
    path = _box(tmp_path / "box.obj")
    cfg = mesh_configs("grasp", path)[0][0]
    _box(path, (0.05, 0.05, 0.03))
    with pytest.raises(VglbError, match="has changed since config"):
        cfg.shape()
    with pytest.raises(VglbError, match="either --size or --scale"):
        mesh_configs("grasp", path, size=0.1, scale=2.0)
    with pytest.raises(VglbError, match="--size must be within"):
        mesh_configs("grasp", path, size=2.0)
    with pytest.raises(VglbError, match="no mesh files"):
        mesh_configs("grasp", tmp_path / "*.stl")
    with pytest.raises(VglbError, match="no such file"):
        mesh_configs("grasp", tmp_path / "missing")


def test_size_ranges_are_drawn_per_mesh_and_the_external_test_meshes_are_never_trained_on(tmp_path):
    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect
    from vglb.objects.mesh_import import content_hash
    from vglb.objects.user_meshes import PYBULLET_DATA_OBJECTS, is_external_test_mesh
    from vglb.selector.train import TrainJob, train

    for k in range(3):
        _box(tmp_path / f"b{k}.obj", (0.05 + 0.01 * k, 0.04, 0.03))
    sized = mesh_configs("grasp", tmp_path, size="0.06:0.22")[0]
    sides = [c.shape().extents.max() for c in sized]
    assert all(0.06 - 1e-9 <= x <= 0.22 + 1e-9 for x in sides) and len(set(np.round(sides, 6))) == 3
    assert [c.id for c in mesh_configs("grasp", tmp_path, size="0.06:0.22")[0]] == [c.id for c in sized]
    with pytest.raises(VglbError, match="--size must be"):
        mesh_configs("grasp", tmp_path, size="0.2:0.1")

    external = mesh_files("pybullet_data")
    assert len(external) == len(PYBULLET_DATA_OBJECTS) == 29
    assert is_external_test_mesh(content_hash(external[10])) and not is_external_test_mesh(content_hash(tmp_path / "b0.obj"))
    cube = [p for p in external if p.name == "cube.obj" and p.parent.name != "toys"]
    configs = mesh_configs("grasp", cube, size=0.06)[0]
    collect(CollectJob("grasp", "test", str(tmp_path / "labels"), repeats=1, behaviors=("g09_top_centre_el90_yaw0_d23",),
                       runner=Runner(workers=1), configs=configs), progress=False)
    with pytest.raises(VglbError, match="test set only"):
        train(TrainJob(tmp_path / "labels", tmp_path / "sel.pt", epochs=1, batch=1, seed=0), log=lambda _: None)
