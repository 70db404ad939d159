"""Label collection: every behavior on every config of a split, R rollouts each.

Work is done per config (one compiled scene, all behaviors, the observation at reset) by a
process pool or by Ray tasks; only the main process writes. Finished configs are committed
to a SQLite journal in one transaction each, so a collection killed at any moment (kill -9
included) loses at most the configs in flight, and the same command finishes the job with no
(config, behavior) pair lost, repeated or half-written. Seeds depend only on (config,
behavior, repeat), so the labels do not depend on the backend, the worker count or the order.
When every config is done, the journal and observation shards are written out as the
dataset files (see vglb/labels/dataset.py for the format). One collection at a time holds a
directory (a lock file); the same command also redoes what a damaged shard or dataset file
lost (observing those configs again) and removes the temporary files of a killed write. A full
disk stops it with one line naming the file it could not write (nothing done is lost), and the
same command resumes once there is space.
After some behaviors are retrained, `reuse` takes the pairs of the unchanged ones (and the
observations) from the earlier collection instead of running them again: by the seeds above,
running them again in the same world would give the same labels.
"""
from __future__ import annotations

import json
import os
import shutil
import sqlite3
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vglb.behaviors.base import STATE_SOURCES, behavior_names, make_behavior
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.errors import VglbError, check_int
from vglb.labels import dataset as ds
from vglb.labels.heuristics import INFERRED, inferred_failure
from vglb.objects.catalogue import SPLITS, Config, catalogue, check_configs
from vglb.paths import atomic_path
from vglb.perception.views import sample_views
from vglb.settings import CollectSettings
from vglb.tasks import cached_env, task_spec

EARLY_STOP_FAILURES = 2  # the paper's early stop: no more rollouts after the second failure


# -- the work of one config (runs in a worker) -----------------------------------------------

def label_config(job: dict) -> dict:
    """Run the job's behaviors on one config and observe it at reset. Pure function of job."""
    cfg = Config.from_dict(job["config"])
    env = cached_env(cfg.task, cfg.split, job["image_size"])
    pairs = []
    for name in job["behaviors"]:
        why = inferred_failure(cfg, name) if job.get("heuristics") else None
        if why is not None:  # F.3: labelled a failure without a run
            pairs.append({"config_id": cfg.id, "behavior": name, "successes": 0, "rollouts": 0, "reasons": [why],
                          "seeds": [], "steps": 0, "physics": [], "artefacts": 0, "physics_steps": 0})
            continue
        outcomes = []
        for k in range(job["repeats"]):
            seed = rollout_seed(cfg.id, name, k)
            r = run_rollout(env, make_behavior(cfg.task, name), cfg, seed, source=job["source"],
                            early_end=job.get("early_end", False))
            outcomes.append(r)
            if sum(not o.success for o in outcomes) >= EARLY_STOP_FAILURES:
                break
        pairs.append({"config_id": cfg.id, "behavior": name, "successes": sum(o.success for o in outcomes),
                      "rollouts": len(outcomes), "reasons": [o.reason for o in outcomes],
                      "seeds": [o.seed for o in outcomes], "steps": int(sum(o.steps for o in outcomes)),
                      # transport keeps each rollout's transferred fraction (the soft label) beside its physics
                      "physics": [o.physics if o.transferred is None else {**o.physics, "transferred": o.transferred}
                                  for o in outcomes],
                      "artefacts": sum(o.artefact for o in outcomes),
                      "physics_steps": int(sum(o.physics_steps for o in outcomes))})
    obs = None
    if job["observe"]:
        env.reset(seed=0, options={"config": cfg})
        views = cfg.camera_views()
        if job["extra_views"]:
            rng = np.random.default_rng(int(cfg.id, 16) % (2**32))
            views = views + sample_views(rng, job["extra_views"])
        obs = {"views": [v.to_dict() for v in views], "arrays": _stack(env.observe_views(views))}
        lo, hi = env.object_box()
        obs["box"] = np.stack([lo, hi])
        obs["pose"] = np.concatenate([env.object_pos(), env.data.xquat[env.obj_body]])
        obs["goal"] = np.asarray(cfg.goal)
    return {"config_id": cfg.id, "pairs": pairs, "obs": obs}


def _stack(views: list[dict]) -> dict:
    return {k: np.stack([v[k] for v in views]) for k in ds.VIEW_ARRAYS}


# -- the journal ---------------------------------------------------------------------------------

class Journal:
    """SQLite record of finished configs; one transaction per config."""

    def __init__(self, path: Path):
        self.db = None
        try:
            self.db = sqlite3.connect(path, isolation_level=None)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=FULL")
            self.db.execute("""CREATE TABLE IF NOT EXISTS pairs (config_id TEXT, behavior TEXT, successes INT,
                               rollouts INT, reasons TEXT, seeds TEXT, steps INT, physics TEXT, artefacts INT,
                               PRIMARY KEY (config_id, behavior))""")
            self.db.execute("CREATE TABLE IF NOT EXISTS observed (config_id TEXT PRIMARY KEY)")
            self.db.execute("SELECT config_id, behavior, successes, rollouts, reasons, seeds, steps, physics, artefacts "
                            "FROM pairs LIMIT 1")
            self.db.execute("SELECT config_id FROM observed LIMIT 1")
        except sqlite3.Error as err:
            if self.db is not None:
                self.db.close()
            if _write_error(err):  # a full disk: the journal is fine
                raise ds.write_failed(Path(path), err) from err
            raise ds.journal_damaged(Path(path), err) from err
        self.path = Path(path)

    @contextmanager
    def _transaction(self):
        """One transaction; a write the disk refuses (full) is one VglbError naming the journal."""
        try:
            with self.db:
                self.db.execute("BEGIN")
                yield
        except sqlite3.Error as err:
            if _write_error(err):
                raise ds.write_failed(self.path, err) from err
            raise

    def done_pairs(self) -> set:
        return set(self.db.execute("SELECT config_id, behavior FROM pairs"))

    def observed(self) -> set:
        return {r[0] for r in self.db.execute("SELECT config_id FROM observed")}

    def commit(self, result: dict, obs_dir: Path) -> None:
        if result["obs"] is not None:  # the shard first: the journal row is the commit point
            _write_shard(obs_dir / f"{result['config_id']}.npz", result["obs"])
        with self._transaction():
            self.db.executemany(
                "INSERT INTO pairs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(p["config_id"], p["behavior"], p["successes"], p["rollouts"], json.dumps(p["reasons"]),
                  json.dumps(p["seeds"]), p["steps"], json.dumps(p["physics"]), p["artefacts"])
                 for p in result["pairs"]])
            if result["obs"] is not None:
                self.db.execute("INSERT INTO observed VALUES (?)", (result["config_id"],))

    def copy_pairs(self, rows: list[dict]) -> None:
        """Rows of another collection's labels (vglb.labels.dataset.load_labels), in one transaction."""
        with self._transaction():
            self.db.executemany(
                "INSERT INTO pairs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(r["config_id"], r["behavior"], r["successes"], r["rollouts"], json.dumps(r["reasons"]),
                  json.dumps(r["seeds"]), r["steps"], r["physics"], r["artefacts"]) for r in rows])

    def mark_observed(self, config_ids: list[str]) -> None:
        with self._transaction():
            self.db.executemany("INSERT INTO observed VALUES (?)", [(i,) for i in config_ids])

    def forget_observed(self, config_ids: list[str], obs_dir: Path) -> None:
        """Drop the observations of config_ids (damaged shards): the next pass observes them again."""
        with self._transaction():
            self.db.executemany("DELETE FROM observed WHERE config_id = ?", [(i,) for i in config_ids])
        for i in config_ids:
            (obs_dir / f"{i}.npz").unlink(missing_ok=True)

    def close(self) -> None:
        self.db.close()


def _write_error(err: sqlite3.Error) -> bool:
    """Whether SQLite failed to write (full disk, I/O error, read-only file), not a damaged journal."""
    return getattr(err, "sqlite_errorcode", 0) & 0xFF in (sqlite3.SQLITE_FULL, sqlite3.SQLITE_IOERR,
                                                          sqlite3.SQLITE_CANTOPEN, sqlite3.SQLITE_READONLY)


def _write_shard(path: Path, obs: dict) -> None:
    with ds.writing(path), atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, box=obs["box"], pose=obs["pose"], goal=obs["goal"],
                     views=np.array(json.dumps(obs["views"])), **obs["arrays"])
            f.flush()
            os.fsync(f.fileno())  # on disk before the journal row that says it is


# -- the collection ------------------------------------------------------------------------------

@dataclass(frozen=True)
class CollectJob(CollectSettings):
    """What `vglb collect` does: every behavior (or `behaviors`) on the split's configs (or the
    given `configs`, e.g. from vglb.objects.user_meshes; or the first `limit`), `repeats`
    rollouts each, the object state from `source`, the paper's 5 views plus `extra_views`
    random ones observed per config at `image_size` px; `early_end`:
    a rollout stops once it can no longer succeed (vglb.behaviors.rollout.run_rollout); `heuristics`:
    supplement F.3's inferred failures (vglb.labels.heuristics), transport only. Its fields and
    their defaults: vglb.settings.CollectSettings."""

    def __post_init__(self):
        task_spec(self.task)
        if self.configs is not None:
            object.__setattr__(self, "configs", check_configs(self.configs, self.task, self.split))
        if self.split not in SPLITS:
            raise VglbError(f"unknown split {self.split!r}; choose one of: {', '.join(SPLITS)}")
        check_int("--repeats", self.repeats, 1, 20)
        if self.limit is not None:
            check_int("--limit", self.limit, 1)
        if self.source not in STATE_SOURCES:
            raise VglbError(f"unknown state source {self.source!r}; choose one of: {', '.join(STATE_SOURCES)}")
        check_int("--extra-views", self.extra_views, 0, 30)
        check_int("image size", self.image_size, 16, 1024)
        if self.behaviors is not None:
            object.__setattr__(self, "behaviors", tuple(self.behaviors))
        try:
            same = self.reuse is not None and Path(self.reuse).resolve() == Path(self.out).resolve()
        except (OSError, RuntimeError) as err:  # a symlink loop
            raise VglbError(f"--reuse {self.reuse} or --out {self.out} cannot be resolved ({err})") from None
        if same:
            raise VglbError(f"--reuse {self.reuse} is the collection itself; give the earlier collection's directory")


def collect(job: CollectJob, progress: bool = True) -> dict:
    """Collect (or finish collecting) the labels of job.task/split into job.out; returns a summary."""
    names = behavior_names(job.task) if job.behaviors is None else list(job.behaviors)
    library = [{"name": n, "params": make_behavior(job.task, n).params()} for n in names]  # validates the names
    configs = catalogue(job.task, job.split) if job.configs is None else list(job.configs)
    if job.limit is not None:
        configs = configs[:job.limit]
    manifest = ds.new_manifest(job.task, job.split, job.repeats, library, [c.id for c in configs], job.source,
                               job.extra_views, job.image_size, EARLY_STOP_FAILURES, job.early_end)
    out = Path(job.out)
    if job.heuristics:
        manifest["heuristics"] = True
    if (out / ds.MANIFEST).is_file() and ds.read_manifest(out).get("heuristics", False) != job.heuristics:
        raise VglbError(f"{out} was collected {'with' if not job.heuristics else 'without'} --heuristics; "
                        "give the same option or another directory")
    if job.reuse is not None:
        reuse_source(Path(job.reuse), manifest)  # a bad --reuse before anything is made
    ds.prepare_dir(out, manifest, configs)
    if ds.is_finalised(out) and ds.intact(out):  # intact verified every observation's checksum
        return ds.info(out, verify=False)
    with ds.collection_lock(out):  # one collection per directory at a time
        ds.prepare_dir(out, manifest, configs)  # again under the lock: another start may have come first
        ds.remove_temps(out)  # left by a run killed while writing a file
        ds.reopen(out)  # a finalised dataset with a damaged file: built again from the journal
        journal = Journal(out / ds.JOURNAL)
        obs_dir = out / ds.SHARDS
        obs_dir.mkdir(exist_ok=True)
        if job.reuse is not None:
            copied, seen = reuse_pairs(journal, obs_dir, Path(job.reuse), manifest)
            print(f"vglb: took {copied} pairs and {seen} observations from {job.reuse}", file=sys.stderr)
        done, observed = journal.done_pairs(), journal.observed()
        bad = ds.damaged_shards(out, [c.id for c in configs if c.id in observed])
        if bad:  # finalise would fail on them every time: observe those configs again
            journal.forget_observed(bad, obs_dir)
            observed -= set(bad)
            print(f"vglb: {len(bad)} observation shard(s) in {obs_dir} were missing or damaged "
                  f"({', '.join(bad[:5])}{', ...' if len(bad) > 5 else ''}); observing those configs again",
                  file=sys.stderr)
        jobs = []
        for c in configs:
            todo = [n for n in names if (c.id, n) not in done]
            if todo or c.id not in observed:
                jobs.append({"config": c.to_dict(), "behaviors": todo, "repeats": job.repeats,
                             "source": job.source, "observe": c.id not in observed,
                             "extra_views": job.extra_views, "image_size": job.image_size,
                             "early_end": job.early_end, "heuristics": job.heuristics})
        bar = _Progress(total_pairs=len(configs) * len(names), done_pairs=len(done), enabled=progress)
        try:
            for result in job.runner.map(label_config, jobs):
                journal.commit(result, obs_dir)
                bar.update(result["pairs"])
        finally:
            bar.close()
            journal.close()
        ds.finalise(out)
    return ds.info(out, verify=False)  # just written: not read back


def observe(out: Path, runner, progress: bool = True) -> tuple[dict, int]:
    """Render the observations of the finalised dataset at `out` when it has none (a label
    table, vglb.labels.dataset) or they are damaged, as its collection did: from its configs,
    views, image size and extra views, running no rollout. Returns its summary and how many
    configs it rendered. Each config's shard is kept as it is done, so a killed run resumes
    where it stopped; observations.h5 is written once all are in. label_config observes at the
    same reset, so the same world's code renders the same arrays."""
    from vglb.world import WORLD_VERSION

    out = Path(out)
    m, _ = ds.load_labels(out, observations=False)  # refuses a foreign or damaged directory
    if not m.get("finalised"):
        raise VglbError(f"{out} is still being collected: run the same 'vglb collect' again "
                        "(it observes each config as it goes)")
    if m.get("world") != WORLD_VERSION:  # another world's scene is not the one its labels were made in
        raise VglbError(f"{out} holds labels of world {m.get('world')}; this vglb simulates world {WORLD_VERSION} "
                        "and cannot render their scenes")
    if ds.intact(out):
        return ds.info(out, verify=False), 0  # intact verified every checksum
    configs = [Config.from_dict(c) for c in ds.read_configs(out, m)]
    with ds.collection_lock(out):
        ds.remove_temps(out)
        obs_dir = out / ds.SHARDS
        obs_dir.mkdir(exist_ok=True)
        present = [c.id for c in configs if (obs_dir / f"{c.id}.npz").exists()]
        done = set(present) - set(ds.damaged_shards(out, present))
        jobs = [{"config": c.to_dict(), "behaviors": [], "repeats": m["repeats"], "source": m["state_source"],
                 "observe": True, "extra_views": m["extra_views"], "image_size": m["image_size"]}
                for c in configs if c.id not in done]
        from tqdm import tqdm

        with tqdm(total=len(configs), initial=len(done), unit="config", disable=not progress,
                  dynamic_ncols=True) as bar:
            for result in runner.map(label_config, jobs):
                _write_shard(obs_dir / f"{result['config_id']}.npz", result["obs"])
                bar.update(1)
        ds.write_observations(out, m["config_ids"])
        shutil.rmtree(obs_dir, ignore_errors=True)
    return ds.info(out, verify=False), len(configs)


# What must agree for another collection's pairs to be the ones this one would run.
_REUSE_IDENTITY = ("world", "task", "split", "repeats", "early_stop_failures", "state_source")


def reuse_source(src: Path, manifest: dict) -> tuple[dict, list]:
    """The manifest and rows of the collection at `src`, if its labels are the ones this one would get."""
    old, rows = ds.load_labels(src)
    diff = [k for k in _REUSE_IDENTITY if old.get(k) != manifest.get(k)]
    if diff or old["schema_version"] < 2:
        raise VglbError(f"--reuse {src}: its labels are not the ones this collection would get (differs in: "
                        f"{', '.join(diff) or 'schema_version, no per-rollout physics'})")
    return old, rows


def reuse_pairs(journal: Journal, obs_dir: Path, src: Path, manifest: dict) -> tuple[int, int]:
    """Copy into `journal` the pairs in `src` of the behaviors whose name and parameters are
    unchanged, for configs of `manifest` not done yet, and (when the image size and views agree)
    the observations of configs not yet observed. Returns (pairs, observations) copied."""
    old, rows = reuse_source(src, manifest)
    params = {b["name"]: b.get("params") for b in old["behaviors"]}
    same = {b["name"] for b in json.loads(json.dumps(manifest["behaviors"])) if params.get(b["name"], ()) == b["params"]}
    wanted = set(manifest["config_ids"])
    done = journal.done_pairs()
    # Inferred labels are not copied: the collection infers its own (the heuristics may have changed).
    take = [r for r in rows if r["behavior"] in same and r["config_id"] in wanted
            and (r["config_id"], r["behavior"]) not in done and not r["reasons"][0].startswith(INFERRED)]
    journal.copy_pairs(take)
    seen = 0
    if old["image_size"] == manifest["image_size"] and old["extra_views"] == manifest["extra_views"]:
        observed = journal.observed()
        need = [i for i in old["config_ids"] if i in wanted and i not in observed]
        copied = []
        for i, record in _old_observations(src, old, need):
            _write_shard(obs_dir / f"{i}.npz", record)
            copied.append(i)
        journal.mark_observed(copied)
        seen = len(copied)
    return len(take), seen


def _old_observations(src: Path, old: dict, need: list[str]):
    """(config id, shard record) for each config of `need` that the collection at `src`
    observed intact: from its observations.h5 once finalised, else from its shards."""
    if old.get("finalised"):
        import h5py

        with h5py.File(src / ds.OBSERVATIONS, "r") as h5:
            index = {i: k for k, i in enumerate(old["config_ids"])}
            for i in need:
                k = index[i]
                try:
                    record = {"box": h5["box"][k], "pose": h5["pose"][k], "goal": h5["goal"][k],
                              "views": json.loads(h5["views"][k]), "arrays": {a: h5[a][k] for a in ds.VIEW_ARRAYS}}
                except Exception as err:  # h5py's read errors name no file
                    raise VglbError(f"--reuse {src}: its {ds.OBSERVATIONS} cannot be read at config {i} "
                                    f"({type(err).__name__}); run 'vglb collect' on it again to rebuild it, "
                                    "or collect without --reuse") from err
                yield i, record
        return
    damaged = set(ds.damaged_shards(src, need))
    for i in need:
        if i not in damaged:
            z = ds.read_shard(src / ds.SHARDS / f"{i}.npz")
            yield i, {"box": z["box"], "pose": z["pose"], "goal": z["goal"], "views": json.loads(str(z["views"])),
                      "arrays": {a: z[a] for a in ds.VIEW_ARRAYS}}


class _Progress:
    """tqdm over (config, behavior) pairs, with rollouts, their rate and the success rate."""

    def __init__(self, total_pairs: int, done_pairs: int, enabled: bool):
        from tqdm import tqdm

        self.bar = tqdm(total=total_pairs, initial=done_pairs, unit="pair", disable=not enabled,
                        dynamic_ncols=True, smoothing=0.05)
        self.rollouts = self.successes = 0
        self.t0 = time.perf_counter()

    def update(self, pairs: list[dict]) -> None:
        self.rollouts += sum(p["rollouts"] for p in pairs)
        self.successes += sum(p["successes"] for p in pairs)
        rate = self.rollouts / max(time.perf_counter() - self.t0, 1e-9)
        self.bar.set_postfix(rollouts=self.rollouts, per_s=f"{rate:.1f}",
                             success=f"{self.successes / max(self.rollouts, 1):.3f}", refresh=False)
        self.bar.update(len(pairs))

    def close(self) -> None:
        self.bar.close()
