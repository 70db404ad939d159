"""Label collection: every behavior on every config of a split, R rollouts each.

Work is done per config (one compiled scene, all behaviors, the observation at reset) by a
process pool or by Ray tasks; only the main process writes. Finished configs are committed
to a SQLite journal in one transaction each, so a collection killed at any moment (kill -9
included) loses at most the configs in flight, and the same command finishes the job with no
(config, behavior) pair lost, repeated or half-written. Seeds depend only on (config,
behavior, repeat), so the labels do not depend on the backend, the worker count or the order.
When every config is done, the journal and observation shards are written out as the
dataset files (see vglb/labels/dataset.py for the format).
"""
from __future__ import annotations

import json
import os
import sqlite3
import time
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.labels import dataset as ds
from vglb.paths import atomic_path

DEFAULT_REPEATS = 5
EARLY_STOP_FAILURES = 2  # the paper's early stop: no more rollouts after the second failure


# -- the work of one config (runs in a worker) -----------------------------------------------

_ENV_CACHE: dict = {}


def cached_env(task: str, split: str, image_size: int):
    """One pose-controlled env per (task, split, image size) and process: workers reuse it."""
    key = (task, split, image_size)
    if key not in _ENV_CACHE:
        from vglb.tasks.tabletop import GraspEnv, PushEnv

        cls = GraspEnv if task == "grasp" else PushEnv
        _ENV_CACHE[key] = cls(split=split, control="pose", render_views=False, image_size=image_size)
    return _ENV_CACHE[key]


def label_config(job: dict) -> dict:
    """Run the job's behaviors on one config and observe it at reset. Pure function of job."""
    from vglb.behaviors.base import make_behavior
    from vglb.behaviors.rollout import rollout_seed, run_rollout
    from vglb.objects.catalogue import Config
    from vglb.sim.camera import sample_views

    cfg = Config.from_dict(job["config"])
    env = cached_env(cfg.task, cfg.split, job["image_size"])
    pairs = []
    for name in job["behaviors"]:
        outcomes = []
        for k in range(job["repeats"]):
            seed = rollout_seed(cfg.id, name, k)
            r = run_rollout(env, make_behavior(cfg.task, name), cfg, seed, source=job["source"])
            outcomes.append(r)
            if sum(not o.success for o in outcomes) >= EARLY_STOP_FAILURES:
                break
        pairs.append({"config_id": cfg.id, "behavior": name, "successes": sum(o.success for o in outcomes),
                      "rollouts": len(outcomes), "reasons": [o.reason for o in outcomes],
                      "seeds": [o.seed for o in outcomes], "steps": int(sum(o.steps for o in outcomes)),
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
    return {k: np.stack([v[k] for v in views]) for k in ("rgb", "depth", "mask", "K", "extrinsics")}


# -- the journal ---------------------------------------------------------------------------------

class Journal:
    """SQLite record of finished configs; one transaction per config."""

    def __init__(self, path: Path):
        self.db = sqlite3.connect(path, isolation_level=None)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=FULL")
        self.db.execute("""CREATE TABLE IF NOT EXISTS pairs (config_id TEXT, behavior TEXT, successes INT,
                           rollouts INT, reasons TEXT, seeds TEXT, steps INT, PRIMARY KEY (config_id, behavior))""")
        self.db.execute("CREATE TABLE IF NOT EXISTS observed (config_id TEXT PRIMARY KEY)")

    def done_pairs(self) -> set:
        return set(self.db.execute("SELECT config_id, behavior FROM pairs"))

    def observed(self) -> set:
        return {r[0] for r in self.db.execute("SELECT config_id FROM observed")}

    def commit(self, result: dict, obs_dir: Path) -> None:
        if result["obs"] is not None:  # the shard first: the journal row is the commit point
            _write_shard(obs_dir / f"{result['config_id']}.npz", result["obs"])
        with self.db:
            self.db.execute("BEGIN")
            self.db.executemany(
                "INSERT INTO pairs VALUES (?, ?, ?, ?, ?, ?, ?)",
                [(p["config_id"], p["behavior"], p["successes"], p["rollouts"], json.dumps(p["reasons"]),
                  json.dumps(p["seeds"]), p["steps"]) for p in result["pairs"]])
            if result["obs"] is not None:
                self.db.execute("INSERT INTO observed VALUES (?)", (result["config_id"],))

    def close(self) -> None:
        self.db.close()


def _write_shard(path: Path, obs: dict) -> None:
    with atomic_path(path) as tmp:
        np.savez(tmp, box=obs["box"], pose=obs["pose"], goal=obs["goal"],
                 views=np.array(json.dumps(obs["views"])), **obs["arrays"])


# -- the collection ------------------------------------------------------------------------------

def collect(task: str, split: str, out, repeats: int = DEFAULT_REPEATS, backend: str = "local",
            workers: int | None = None, limit: int | None = None, address: str | None = None,
            source: str = "ground_truth", extra_views: int = 0, image_size: int = 128,
            behaviors: list[str] | None = None, progress: bool = True) -> dict:
    """Collect (or finish collecting) the labels of task/split into `out`; returns a summary."""
    from vglb.behaviors.base import STATE_SOURCES, behavior_names, make_behavior
    from vglb.objects.catalogue import catalogue

    if backend not in ("local", "ray"):
        raise VglbError(f"unknown backend {backend!r}; choose 'local' or 'ray'")
    if not 1 <= repeats <= 20:
        raise VglbError(f"--repeats must be 1..20, got {repeats}")
    if source not in STATE_SOURCES:
        raise VglbError(f"unknown state source {source!r}; choose one of: {', '.join(STATE_SOURCES)}")
    if workers is not None and workers < 1:
        raise VglbError(f"--workers must be at least 1, got {workers}")
    names = behavior_names(task) if behaviors is None else list(behaviors)
    for n in names:
        make_behavior(task, n)  # validates names
    configs = catalogue(task, split)
    if limit is not None:
        if limit < 1:
            raise VglbError(f"--limit must be at least 1, got {limit}")
        configs = configs[:limit]
    manifest = ds.new_manifest(task, split, repeats, names, [c.id for c in configs], source, extra_views,
                               image_size, EARLY_STOP_FAILURES)
    out = Path(out)
    ds.prepare_dir(out, manifest)
    if ds.is_finalised(out):
        return ds.info(out)
    journal = Journal(out / ds.JOURNAL)
    obs_dir = out / ds.SHARDS
    obs_dir.mkdir(exist_ok=True)
    done, observed = journal.done_pairs(), journal.observed()
    jobs = []
    for c in configs:
        todo = [n for n in names if (c.id, n) not in done]
        if todo or c.id not in observed:
            jobs.append({"config": c.to_dict(), "behaviors": todo, "repeats": repeats, "source": source,
                         "observe": c.id not in observed, "extra_views": extra_views, "image_size": image_size})
    bar = _Progress(total_pairs=len(configs) * len(names), done_pairs=len(done), enabled=progress)
    try:
        for result in run_jobs(label_config, jobs, backend, workers, address):
            journal.commit(result, obs_dir)
            bar.update(result["pairs"])
    finally:
        bar.close()
        journal.close()
    ds.finalise(out)
    return ds.info(out)


def run_jobs(fn, jobs: list[dict], backend: str = "local", workers: int | None = None, address: str | None = None):
    """Yield fn(job) for every job, in completion order: in this process (1 worker), a spawn
    process pool, or Ray. `fn` must be a module-level function (workers import it)."""
    if not jobs:
        return
    if backend == "ray":
        yield from _run_ray(fn, jobs, workers, address)
        return
    workers = workers or len(os.sched_getaffinity(0))
    if workers == 1:
        for job in jobs:
            yield fn(job)
        return
    import multiprocessing as mp

    # spawn, not fork: each worker gets a fresh GL and MuJoCo state.
    with mp.get_context("spawn").Pool(workers, initializer=_worker_init) as pool:
        yield from pool.imap_unordered(fn, jobs, chunksize=1)


def _worker_init() -> None:
    os.environ["OMP_NUM_THREADS"] = "1"  # one core per worker process (read when torch loads)
    import vglb  # noqa: F401  (GL backend chosen before MuJoCo loads)


def _run_ray(fn, jobs: list[dict], workers: int | None, address: str | None):
    try:
        import ray
    except ImportError as err:
        raise VglbError("the Ray backend needs ray: pip install 'ray==2.60.0'") from err
    started = not ray.is_initialized()
    if started:
        kwargs = {"address": address} if address else {"num_cpus": workers or len(os.sched_getaffinity(0))}
        ray.init(include_dashboard=False, logging_level="ERROR", log_to_driver=False, **kwargs)
    try:
        task = ray.remote(num_cpus=1)(fn)
        pending = [task.remote(j) for j in jobs]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()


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
