"""Label tables: a finalised dataset without its observations (what labels/ commits), read for
its labels alone and made whole again by `vglb dataset observe`, which renders the same arrays
the collection did without a rollout."""
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from vglb.errors import VglbError
from vglb.jobs import Runner
from vglb.labels import dataset as ds
from vglb.labels.collect import CollectJob, collect, observe
from vglb.labels.dataset import LabelDataset, info

BEHAVIORS = ("g03_top_centre_el90_yaw0_d10", "g22_side_+y_el63_yaw0_d23")


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    """A small collection, two random views besides the paper's five, at a small image size."""
    out = tmp_path_factory.mktemp("collected") / "ds"
    collect(CollectJob(task="grasp", split="test", out=str(out), repeats=1, limit=3, behaviors=BEHAVIORS,
                       extra_views=2, image_size=32, runner=Runner(workers=1)), progress=False)
    return out


def _table(collected, dst):
    """A copy of the collection as the repository commits it: manifest, configs and labels."""
    dst.mkdir()
    for name in (ds.MANIFEST, ds.CONFIGS, ds.LABELS):
        shutil.copy(collected / name, dst / name)
    return dst


def _arrays(path):
    with h5py.File(path / ds.OBSERVATIONS, "r") as h5:
        return {k: h5[k][:] for k in h5}, dict(h5.attrs), {k: dict(h5[k].attrs) for k in h5}


def _assert_same_observations(a, b):
    (xa, attrs_a, sets_a), (xb, attrs_b, sets_b) = _arrays(a), _arrays(b)
    assert set(xa) == set(xb) == set(ds.CHECKED) | {ds.CHECKSUMS}
    for k in xa:
        assert xa[k].dtype == xb[k].dtype and xa[k].shape == xb[k].shape, k
        assert np.array_equal(xa[k], xb[k]), f"{k} differs"
    assert attrs_a == attrs_b and sets_a == sets_b


def test_rebuilt_observations_equal_the_collected_ones_array_for_array(collected, tmp_path, monkeypatch):
    table = _table(collected, tmp_path / "table")
    ran = []
    import vglb.labels.collect as lc

    real = lc.run_rollout
    monkeypatch.setattr(lc, "run_rollout", lambda *a, **k: ran.append(1) or real(*a, **k))
    summary, rendered = observe(table, Runner(workers=1), progress=False)
    assert rendered == 3 and not ran  # not a single rollout
    _assert_same_observations(table, collected)
    assert summary == info(collected, verify=False)
    assert ds.intact(table) and not (table / ds.SHARDS).exists()
    assert sorted(p.name for p in table.iterdir()) == sorted([ds.MANIFEST, ds.CONFIGS, ds.LABELS, ds.OBSERVATIONS])
    # whole again: it trains as the collection does, item for item
    a, b = LabelDataset(table), LabelDataset(collected)
    assert all(np.array_equal(a[i][k], b[i][k]) for i in range(3) for k in ("rgb", "depth", "mask", "label"))
    assert observe(table, Runner(workers=1), progress=False)[1] == 0  # nothing left to render


def test_two_workers_render_the_same_arrays(collected, tmp_path):
    table = _table(collected, tmp_path / "table")
    observe(table, Runner(workers=2), progress=False)
    _assert_same_observations(table, collected)


def test_a_table_reads_its_labels_and_says_how_to_render_the_rest(collected, tmp_path, capsys):
    table = _table(collected, tmp_path / "table")
    assert ds.is_table(table) and not ds.intact(table)
    summary = info(table)
    assert summary["observations"] == {"rendered": False}
    want = info(collected)
    assert {k: v for k, v in summary.items() if k != "observations"} == \
        {k: v for k, v in want.items() if k != "observations"}
    assert want["observations"] == {"rendered": True, "checksums": "sha256"}
    labels = LabelDataset(table, observations=False)  # the rates alone: evaluate's oracle row
    assert np.array_equal(labels.success_rate, LabelDataset(collected).success_rate)
    with pytest.raises(VglbError, match=r"label table without observations: 'vglb dataset observe .*table' renders"):
        LabelDataset(table)
    with pytest.raises(VglbError, match="vglb dataset observe"):  # collecting it again would run nothing
        collect(CollectJob(task="grasp", split="test", out=str(table), repeats=1, limit=3, behaviors=BEHAVIORS,
                           extra_views=2, image_size=32, runner=Runner(workers=1)), progress=False)
    from vglb.cli import main

    assert main(["dataset", "info", str(table)]) == 0
    assert f"vglb dataset observe {table}' renders them" in capsys.readouterr().out
    import pyarrow.parquet as pq

    assert pq.ParquetFile(table / ds.LABELS).metadata.row_group(0).column(0).compression == "ZSTD"


def test_observe_resumes_from_its_shards_and_redoes_a_damaged_one(collected, tmp_path, monkeypatch):
    table = _table(collected, tmp_path / "table")
    ids = ds.read_manifest(table)["config_ids"]
    import vglb.labels.collect as lc

    real, calls = lc.label_config, []

    def killed_after_two(job):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(job["config"]["id"])
        return real(job)

    monkeypatch.setattr(lc, "label_config", killed_after_two)
    with pytest.raises(KeyboardInterrupt):
        observe(table, Runner(workers=1), progress=False)
    assert not (table / ds.OBSERVATIONS).exists() and ds.is_table(table)
    (table / ds.SHARDS / f"{ids[1]}.npz").write_bytes(b"not a shard")  # damaged by the kill, say
    calls.clear()
    monkeypatch.setattr(lc, "label_config", real)
    seen = []
    monkeypatch.setattr(lc, "label_config", lambda job: seen.append(job["config"]["id"]) or real(job))
    observe(table, Runner(workers=1), progress=False)
    assert seen == [ids[1], ids[2]]  # the intact shard kept, the damaged one and the missing one rendered
    _assert_same_observations(table, collected)


def test_damaged_observations_of_a_table_are_rendered_again(collected, tmp_path):
    table = _table(collected, tmp_path / "table")
    shutil.copy(collected / ds.OBSERVATIONS, table / ds.OBSERVATIONS)
    with h5py.File(table / ds.OBSERVATIONS, "r+") as h5:
        h5["depth"][0] = h5["depth"][0] + 1.0
    with pytest.raises(VglbError, match=r"fails its checksum .*'vglb dataset observe .*' renders them again"):
        info(table)
    assert observe(table, Runner(workers=1), progress=False)[1] == 3
    _assert_same_observations(table, collected)


def test_observe_refuses_what_it_cannot_render(collected, tmp_path):
    from vglb.cli import main

    with pytest.raises(VglbError, match="does not exist"):
        observe(tmp_path / "nothing", Runner(workers=1), progress=False)
    other = _table(collected, tmp_path / "other")
    m = ds.read_manifest(other)
    import json

    (other / ds.MANIFEST).write_text(json.dumps({**m, "world": m["world"] - 1}))
    with pytest.raises(VglbError, match="labels of world .* cannot render their scenes"):
        observe(other, Runner(workers=1), progress=False)
    half = _table(collected, tmp_path / "half")
    (half / ds.MANIFEST).write_text(json.dumps({**m, "finalised": False}))
    with pytest.raises(VglbError, match="still being collected"):
        observe(half, Runner(workers=1), progress=False)
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert main(["dataset", "observe", str(foreign)]) == 2
    assert sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]


COMMITTED = Path(__file__).resolve().parent.parent / "labels"


def test_every_committed_table_is_of_this_world_and_reads_without_renders(tmp_path):
    """What labels/ commits (its three files; a checkout that rendered or collected there has
    more, which git ignores): finalised tables of this world, read without observations."""
    from vglb.world import WORLD_VERSION

    tables = sorted(p.parent for p in COMMITTED.glob("*/*/manifest.json"))
    assert tables, "labels/ holds no table"
    for src in tables:
        t = tmp_path / src.parent.name / src.name
        t.mkdir(parents=True)
        for name in (ds.MANIFEST, ds.CONFIGS, ds.LABELS):
            shutil.copy(src / name, t / name)
        assert ds.is_table(t), t
        m, rows = ds.load_labels(t, observations=False)
        assert m["world"] == WORLD_VERSION and m["finalised"], t
        summary = info(t)
        assert summary["observations"] == {"rendered": False}
        assert summary["counts"]["configs_done"] == summary["counts"]["configs"] == len(m["config_ids"]), t


def test_the_committed_grasp_test_table_renders_and_trains_one_epoch(tmp_path):
    """A fresh clone's path to a trained selector: copy the committed table, render its
    observations (no rollout), train one epoch on its first configs; the checkpoint scores the
    table's behaviors. (The test split's labels here only exercise the path: selectors train on
    the train splits.)"""
    from vglb.cli import main
    from vglb.selector.checkpoint import load_checkpoint

    src = COMMITTED / "grasp" / "test"
    table = tmp_path / "table"
    table.mkdir()
    for name in (ds.MANIFEST, ds.CONFIGS, ds.LABELS):
        shutil.copy(src / name, table / name)
    summary, rendered = observe(table, Runner(workers=2), progress=False)
    assert rendered == summary["counts"]["configs"] and ds.intact(table)
    out = tmp_path / "selector.pt"
    assert main(["train", "--task", "grasp", "--data", str(table), "--out", str(out), "--epochs", "1",
                 "--limit", "12"]) == 0
    names = [b["name"] for b in ds.load_labels(table, observations=False)[0]["behaviors"]]
    _, payload = load_checkpoint(out, task="grasp", behaviors=names)
    assert payload["behaviors"] == names
