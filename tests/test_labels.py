import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

from vglb.errors import VglbError
from vglb.labels.collect import collect
from vglb.labels.dataset import LabelDataset, info

BEHAVIORS = ["g03_top_centre_el90_yaw0_d10", "g09_top_centre_el90_yaw0_d23", "g22_side_+y_el63_yaw0_d23"]
SMALL = dict(task="grasp", split="test", repeats=2, limit=3, behaviors=BEHAVIORS, progress=False)

COLLECT_SCRIPT = """
import sys
from vglb.labels.collect import collect
collect("grasp", "test", sys.argv[1], repeats=2, limit=3, behaviors={behaviors!r}, workers=1, progress=False)
"""


def _rows(path):
    import pyarrow.parquet as pq

    return pq.read_table(path / "labels.parquet").to_pylist()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "ds"
    collect(**SMALL, out=out, workers=1)
    return out


def test_dataset_files_and_reader(reference):
    rows = _rows(reference)
    assert len(rows) == 3 * 3
    for r in rows:
        assert 1 <= r["rollouts"] <= 2 and len(r["seeds"]) == r["rollouts"] == len(r["reasons"])
        assert r["success_rate"] == r["successes"] / 2
    data = LabelDataset(reference)
    assert len(data) == 3 and data.behaviors == BEHAVIORS
    item = data[0]
    assert item["rgb"].shape == (5, 128, 128, 3) and item["depth"].dtype == np.float32
    assert item["extrinsics"].shape == (5, 4, 4) and item["label"].shape == (3,)
    assert set(np.unique(item["mask"])) <= {0, 1, 2, 3} and (item["mask"] == 1).sum() > 100
    summary = info(reference)
    assert summary["finalised"] and summary["counts"]["pairs_done"] == 9 and summary["schema_version"] == 1
    assert set(summary["behaviors"]) == set(BEHAVIORS)
    assert not (reference / "shards").exists()


def test_resume_after_kill_9_matches_uninterrupted_run(reference, tmp_path):
    out = tmp_path / "killed"
    script = COLLECT_SCRIPT.format(behaviors=BEHAVIORS)
    proc = subprocess.Popen([sys.executable, "-c", script, str(out)])
    journal = out / "journal.sqlite"
    deadline = time.time() + 120
    committed = 0
    while time.time() < deadline and proc.poll() is None:  # kill once the first config is in
        if journal.exists():
            try:
                db = sqlite3.connect(f"file:{journal}?mode=ro", uri=True)
                committed = db.execute("SELECT COUNT(*) FROM observed").fetchone()[0]
                db.close()
            except sqlite3.DatabaseError:
                committed = 0
            if committed >= 1:
                break
        time.sleep(0.05)
    assert proc.poll() is None, "collection finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 1 <= committed < 3 and not (out / "labels.parquet").exists()
    partial = info(out)
    assert not partial["finalised"] and 3 <= partial["counts"]["pairs_done"] < 9
    subprocess.run([sys.executable, "-c", script, str(out)], check=True)
    assert _rows(out) == _rows(reference)
    assert json.dumps(info(out), sort_keys=True) == json.dumps(info(reference), sort_keys=True)
    # Running again on a finished dataset changes nothing.
    before = (out / "labels.parquet").read_bytes()
    collect(**SMALL, out=out, workers=1)
    assert (out / "labels.parquet").read_bytes() == before


def test_two_workers_and_ray_give_identical_labels(reference, tmp_path):
    collect(**SMALL, out=tmp_path / "pool", workers=2)
    assert _rows(tmp_path / "pool") == _rows(reference)
    collect(**SMALL, out=tmp_path / "ray", backend="ray", workers=2)
    assert _rows(tmp_path / "ray") == _rows(reference)
    assert json.dumps(info(tmp_path / "ray"), sort_keys=True) == json.dumps(info(reference), sort_keys=True)


def test_foreign_or_corrupted_directories_are_refused_untouched(tmp_path, reference):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(VglbError, match="not a vglb label dataset"):
        collect(**SMALL, out=foreign)
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"] and (foreign / "notes.txt").read_text() == "mine"

    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "manifest.json").write_text("{not json")
    with pytest.raises(VglbError, match="corrupted"):
        collect(**SMALL, out=broken)
    assert (broken / "manifest.json").read_text() == "{not json"

    labels = (reference / "labels.parquet").read_bytes()
    with pytest.raises(VglbError, match="different collection"):
        collect(**{**SMALL, "repeats": 3}, out=reference)
    assert (reference / "labels.parquet").read_bytes() == labels

    out = subprocess.run([sys.executable, "-m", "vglb.cli", "dataset", "info", str(foreign)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and out.stderr.count("\n") == 1


def test_cli_lists_behaviors_and_dataset_info(reference):
    out = subprocess.run([sys.executable, "-m", "vglb.cli", "behaviors", "--task", "grasp", "--json"],
                         capture_output=True, text=True, check=True)
    lib = json.loads(out.stdout)["behaviors"]
    assert len(lib) == 30 and len({b["name"] for b in lib}) == 30
    assert sum(b["params"]["top_grasp"] for b in lib) == 18
    out = subprocess.run([sys.executable, "-m", "vglb.cli", "dataset", "info", str(reference), "--json"],
                         capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == json.loads(json.dumps(info(reference)))
