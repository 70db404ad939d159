"""The label dataset: a documented, versioned directory that a PyTorch dataset reads directly.

Layout of a dataset directory (schema version 1):

    manifest.json      format "vglb-labels", schema_version, task, split, repeats,
                       early_stop_failures, state_source, image_size, extra_views,
                       behaviors [{name, params}], config_ids (the order of every table),
                       finalised (true once the files below are complete)
    configs.jsonl      one Config per line (vglb.objects.catalogue.Config.to_dict), in order
    labels.parquet     one row per (config, behavior): config_id, behavior, successes,
                       rollouts, success_rate, reasons (list of str), seeds (list of int),
                       steps (control steps run)
    observations.h5    per config, at reset: rgb [N,V,H,W,3] uint8, depth [N,V,H,W] float32 (m,
                       0 = no hit), mask [N,V,H,W] uint8 (0 background, 1 object, 2 robot,
                       3 table), K [N,V,3,3], extrinsics [N,V,4,4] (camera-to-world, OpenCV),
                       box [N,2,3] (world-aligned lo, hi), pose [N,7] (position, quat wxyz),
                       goal [N,3], views [N] (JSON of the camera Views), config_id [N]
    journal.sqlite     the collection's journal (resume and audit); shards/ while collecting

success_rate = successes / repeats: with the early stop (no rollout after the second failure)
the rollouts not run count as failures, as in the paper. A success label is success_rate >=
0.8 (NOTES.md), i.e. 4 or 5 of 5 rollouts.
"""
from __future__ import annotations

import json
import os
import shutil
import sqlite3
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.paths import atomic_path

FORMAT = "vglb-labels"
SCHEMA_VERSION = 1
MANIFEST, CONFIGS, LABELS, OBSERVATIONS = "manifest.json", "configs.jsonl", "labels.parquet", "observations.h5"
JOURNAL, SHARDS = "journal.sqlite", "shards"
SUCCESS_THRESHOLD = 0.8
# Fields that must agree for a second run to continue a collection.
_IDENTITY = ("format", "schema_version", "task", "split", "repeats", "early_stop_failures", "state_source",
             "image_size", "extra_views", "behaviors", "config_ids")


def new_manifest(task, split, repeats, behaviors, config_ids, source, extra_views, image_size, early_stop) -> dict:
    from vglb.behaviors.base import make_behavior

    return {"format": FORMAT, "schema_version": SCHEMA_VERSION, "task": task, "split": split,
            "repeats": repeats, "early_stop_failures": early_stop, "state_source": source,
            "image_size": image_size, "extra_views": extra_views,
            "behaviors": [{"name": n, "params": make_behavior(task, n).params()} for n in behaviors],
            "config_ids": list(config_ids), "finalised": False}


def read_manifest(path: Path) -> dict:
    path = Path(path)
    f = path / MANIFEST
    if not f.is_file():
        raise VglbError(f"{path} is not a vglb label dataset (no {MANIFEST})")
    try:
        m = json.loads(f.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise VglbError(f"{f} is corrupted ({err}); nothing was changed") from err
    if not isinstance(m, dict) or m.get("format") != FORMAT:
        raise VglbError(f"{path} is not a vglb label dataset ({MANIFEST} is not of format {FORMAT!r})")
    if m.get("schema_version") != SCHEMA_VERSION:
        raise VglbError(f"{path} has schema version {m.get('schema_version')}; this vglb reads {SCHEMA_VERSION}")
    return m


def prepare_dir(out: Path, manifest: dict) -> None:
    """Start a new collection in `out`, or check that `out` holds this same one."""
    if out.exists() and not out.is_dir():
        raise VglbError(f"{out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()):
        old = read_manifest(out)  # refuses foreign or corrupted directories
        diff = [k for k in _IDENTITY if old.get(k) != manifest.get(k)]
        if diff:
            raise VglbError(f"{out} holds a different collection (differs in: {', '.join(diff)}); "
                            "use another --out, or remove it to start over")
        return
    out.mkdir(parents=True, exist_ok=True)
    from vglb.objects.catalogue import catalogue

    by_id = {c.id: c for c in catalogue(manifest["task"], manifest["split"])}
    _atomic_text(out / CONFIGS, "".join(json.dumps(by_id[i].to_dict()) + "\n" for i in manifest["config_ids"]))
    _atomic_text(out / MANIFEST, json.dumps(manifest, indent=1))


def is_finalised(out: Path) -> bool:
    return bool(read_manifest(out).get("finalised"))


def _atomic_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())


def _journal_rows(out: Path, repeats: int) -> list[dict]:
    path = out / JOURNAL
    if not path.exists():
        return []
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        rows = db.execute("SELECT config_id, behavior, successes, rollouts, reasons, seeds, steps FROM pairs").fetchall()
    except sqlite3.DatabaseError as err:
        raise VglbError(f"{path} is corrupted ({err})") from err
    finally:
        db.close()
    return [{"config_id": r[0], "behavior": r[1], "successes": r[2], "rollouts": r[3],
             "success_rate": r[2] / repeats,
             "reasons": json.loads(r[4]), "seeds": json.loads(r[5]), "steps": r[6]} for r in rows]


def finalise(out: Path) -> bool:
    """Write labels.parquet and observations.h5 once every pair and observation is in."""
    import h5py
    import pyarrow as pa
    import pyarrow.parquet as pq

    m = read_manifest(out)
    if m.get("finalised"):
        return True
    rows = _journal_rows(out, m["repeats"])
    ids, names = m["config_ids"], [b["name"] for b in m["behaviors"]]
    if len(rows) != len(ids) * len(names):
        return False
    shards = out / SHARDS
    if not all((shards / f"{i}.npz").exists() for i in ids):
        return False
    order = {(i, n): k for k, (i, n) in enumerate((i, n) for i in ids for n in names)}
    rows.sort(key=lambda r: order[(r["config_id"], r["behavior"])])
    table = pa.table({k: [r[k] for r in rows] for k in ("config_id", "behavior", "successes", "rollouts",
                                                          "success_rate", "reasons", "seeds", "steps")})
    with atomic_path(out / LABELS) as tmp:
        pq.write_table(table, tmp)
    with atomic_path(out / OBSERVATIONS) as tmp:
        with h5py.File(tmp, "w") as h5:
            with np.load(shards / f"{ids[0]}.npz") as z:
                shapes = {k: z[k].shape for k in z.files}
            n = len(ids)
            sets = {}
            for key, dtype in (("rgb", np.uint8), ("depth", np.float32), ("mask", np.uint8), ("K", np.float64),
                               ("extrinsics", np.float64), ("box", np.float64), ("pose", np.float64),
                               ("goal", np.float64)):
                shape = shapes[key]
                chunks = (1,) + shape
                sets[key] = h5.create_dataset(key, (n,) + shape, dtype=dtype, chunks=chunks,
                                              compression="gzip", compression_opts=4, shuffle=True)
            views = h5.create_dataset("views", (n,), dtype=h5py.string_dtype())
            cid = h5.create_dataset("config_id", (n,), dtype=h5py.string_dtype())
            for k, i in enumerate(ids):
                with np.load(shards / f"{i}.npz") as z:
                    for key, d in sets.items():
                        d[k] = z[key]
                    views[k] = str(z["views"])
                cid[k] = i
            h5.attrs["schema_version"] = SCHEMA_VERSION
    m["finalised"] = True
    _atomic_text(out / MANIFEST, json.dumps(m, indent=1))
    shutil.rmtree(shards, ignore_errors=True)
    return True


def load_labels(out: Path) -> tuple[dict, list[dict]]:
    """The manifest and the label rows (from labels.parquet, or the journal while collecting)."""
    out = Path(out)
    m = read_manifest(out)
    if m.get("finalised"):
        import pyarrow.parquet as pq

        try:
            rows = pq.read_table(out / LABELS).to_pylist()
        except Exception as err:
            raise VglbError(f"{out / LABELS} is unreadable ({err})") from err
    else:
        rows = _journal_rows(out, m["repeats"])
    return m, rows


def info(out: Path) -> dict:
    """Schema, counts and the per-behavior (and per-category) success table of a dataset.
    Holds the labels' summary only, so equal labels print equal JSON."""
    m, rows = load_labels(out)
    names = [b["name"] for b in m["behaviors"]]
    configs = [json.loads(line) for line in (Path(out) / CONFIGS).read_text().splitlines()]
    category = {c["id"]: c["category"] for c in configs}
    rate = {(r["config_id"], r["behavior"]): r["success_rate"] for r in rows}
    done_ids = [i for i in m["config_ids"] if all((i, n) in rate for n in names)]
    summary = {"format": FORMAT, "schema_version": m["schema_version"], "task": m["task"], "split": m["split"],
               "finalised": bool(m.get("finalised")), "repeats": m["repeats"], "state_source": m["state_source"],
               "counts": {"configs": len(m["config_ids"]), "configs_done": len(done_ids), "behaviors": len(names),
                          "pairs_done": len(rows), "rollouts": int(sum(r["rollouts"] for r in rows))}}
    if not done_ids:
        return summary
    mat = np.array([[rate[(i, n)] for n in names] for i in done_ids])
    cats = sorted({category[i] for i in done_ids})
    per_cat = {c: np.array([category[i] == c for i in done_ids]) for c in cats}
    best_fixed = int(np.argmax(mat.mean(0)))
    summary["behaviors"] = {n: {"success_rate": round(float(mat[:, j].mean()), 4),
                                "labelled_success": round(float((mat[:, j] >= SUCCESS_THRESHOLD).mean()), 4),
                                "per_category": {c: round(float(mat[sel, j].mean()), 4) for c, sel in per_cat.items()},
                                # configs where no behavior does better (ties count), some succeeding
                                "best_for": int(((mat[:, j] >= mat.max(1)) & (mat.max(1) > 0)).sum())}
                            for j, n in enumerate(names)}
    summary["oracle"] = {"success_rate": round(float(mat.max(1).mean()), 4),
                         "labelled_success": round(float((mat.max(1) >= SUCCESS_THRESHOLD).mean()), 4),
                         "per_category": {c: round(float(mat[sel].max(1).mean()), 4) for c, sel in per_cat.items()}}
    summary["best_fixed"] = {"behavior": names[best_fixed], "success_rate": round(float(mat[:, best_fixed].mean()), 4),
                             "per_category": {c: round(float(mat[sel, best_fixed].mean()), 4) for c, sel in per_cat.items()}}
    summary["categories"] = {c: int(sel.sum()) for c, sel in per_cat.items()}
    return summary


class LabelDataset:
    """A map-style dataset (works with torch.utils.data.DataLoader) over a finalised directory.

    Item i: the observation of config i (rgb, depth, mask as int64, K, extrinsics, box, pose,
    goal), its success rates over the behaviors (in manifest order) and the binary labels."""

    def __init__(self, path, threshold: float = SUCCESS_THRESHOLD):
        self.path = Path(path)
        m, rows = load_labels(self.path)
        if not m.get("finalised"):
            raise VglbError(f"{self.path} is still being collected: run the same 'vglb collect' again to finish it")
        self.manifest = m
        self.behaviors = [b["name"] for b in m["behaviors"]]
        self.config_ids = m["config_ids"]
        col = {n: j for j, n in enumerate(self.behaviors)}
        row = {i: k for k, i in enumerate(self.config_ids)}
        self.success_rate = np.zeros((len(self.config_ids), len(self.behaviors)), np.float32)
        for r in rows:
            self.success_rate[row[r["config_id"]], col[r["behavior"]]] = r["success_rate"]
        self.labels = (self.success_rate >= threshold).astype(np.float32)
        self.configs = [json.loads(line) for line in (self.path / CONFIGS).read_text().splitlines()]
        self._h5 = None

    def __len__(self) -> int:
        return len(self.config_ids)

    def _file(self):
        if self._h5 is None:  # opened lazily: one handle per DataLoader worker
            import h5py

            self._h5 = h5py.File(self.path / OBSERVATIONS, "r")
        return self._h5

    def __getitem__(self, i: int) -> dict:
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        h5 = self._file()
        item = {k: h5[k][i] for k in ("rgb", "depth", "K", "extrinsics", "box", "pose", "goal")}
        item["mask"] = h5["mask"][i].astype(np.int64)
        item["success_rate"] = self.success_rate[i]
        item["label"] = self.labels[i]
        item["index"] = i
        return item
