"""Learning the push library: the push controller's parameters per training subset, by the
cross-entropy method over rollouts.

The subsets are supplement E.2's: its list names 26 entries of which "knives rotated 0" and
"knives rotated 90" appear twice; read as a set, it has 24 distinct subsets (cameras, caps,
baskets, earphones, bottles, bowls, cups, cans; keyboards, buses, cars and knives each at
0/45/90/135 deg), and the 25th behavior is the general one trained on every training config.

CEM (per subset, seeded): parameters are searched in their ranges scaled to [0, 1]; each
iteration draws `population` candidates around the mean (the first iteration's first
candidate is the mean itself, i.e. the untrained defaults), scores each by its success rate
over `configs` configs of the subset drawn for that iteration (ties broken by the mean final
distance to the goal), refits mean and spread to the best quarter, and keeps the best
candidate seen. The learned parameters are then measured on every config of the subset (up
to `measure` of them), beside the untrained defaults on the same configs.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from vglb.behaviors.push import PARAMS, PushController, clip_params, default_params
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.errors import VglbError, check_int
from vglb.jobs import Runner
from vglb.objects.catalogue import Config, catalogue
from vglb.paths import atomic_path
from vglb.settings import SUBSETS
from vglb.tasks import cached_env
from vglb.world import WORLD_VERSION


def behavior_name(subset: str) -> str:
    return f"p{SUBSETS.index(subset):02d}_{subset}"


def subset_configs(subset: str, split: str = "train") -> list:
    if subset not in SUBSETS:
        raise VglbError(f"unknown push subset {subset!r}; choose one of: {', '.join(SUBSETS)}")
    configs = catalogue("push", split)
    if subset == "general":
        return configs
    category, _, yaw = subset.partition("_")
    return [c for c in configs if c.category == category and (not yaw or round(c.yaw) == int(yaw))]


def score(make, configs: list, seed: int) -> tuple:
    """(success rate, mean final distance) on `configs` of the behavior `make()` builds, one
    rollout each with seeds of (config, seed): every push learner is measured this way."""
    env = cached_env("push", configs[0].split, 128)
    runs = [run_rollout(env, make(), c, rollout_seed(c.id, "cem", seed)) for c in configs]
    return float(np.mean([r.success for r in runs])), float(np.mean([r.final_distance for r in runs]))


def _score(params: dict, configs: list, seed: int) -> tuple:
    return score(lambda: PushController(params=params), configs, seed)


def _score_job(job: dict) -> tuple:
    return job["k"], _score(job["params"], [Config.from_dict(c) for c in job["configs"]], job["seed"])


def measured_configs(pool: list, measure: int, seed: int) -> list:
    """The configs a trained push behavior is measured on: the whole subset, or `measure` of it."""
    if len(pool) <= measure:
        return pool
    return [pool[int(i)] for i in np.random.default_rng([seed, 99]).choice(len(pool), measure, replace=False)]


def cem(subset: str, iterations: int = 8, population: int = 12, configs: int = 8, seed: int = 0,
        measure: int = 40, runner: Runner = Runner(workers=1), log=print) -> dict:
    """Learn one push behavior's parameters on its subset; returns its library entry."""
    pool = subset_configs(subset)
    if not pool:
        raise VglbError(f"push subset {subset!r} has no training configs")
    check_int("--iterations", iterations, 1)
    check_int("--population", population, 2)
    check_int("--configs", configs, 1)
    names = list(PARAMS)
    lo, hi = np.array([PARAMS[n][1] for n in names]), np.array([PARAMS[n][2] for n in names])
    to_params = lambda x: clip_params(dict(zip(names, lo + np.clip(x, 0, 1) * (hi - lo))))  # noqa: E731
    x0 = (np.array([default_params()[n] for n in names]) - lo) / (hi - lo)
    rng = np.random.default_rng([seed, SUBSETS.index(subset)])
    mean, std = x0.copy(), np.full(len(names), 0.25)
    best, best_key, history, t0 = x0, None, [], time.perf_counter()
    for it in range(iterations):
        batch = [pool[int(i)] for i in rng.choice(len(pool), min(configs, len(pool)), replace=False)]
        xs = np.clip(mean + std * rng.standard_normal((population, len(names))), 0, 1)
        if it == 0:
            xs[0] = x0  # the untrained controller competes too
        jobs = [{"k": k, "params": to_params(x), "configs": [c.to_dict() for c in batch], "seed": seed}
                for k, x in enumerate(xs)]
        scores = dict(runner.map(_score_job, jobs))
        keys = [(scores[k][0], -scores[k][1]) for k in range(population)]
        order = sorted(range(population), key=lambda k: keys[k], reverse=True)
        elite = xs[order[:max(2, population // 4)]]
        mean, std = elite.mean(0), np.maximum(elite.std(0), 0.03)
        if best_key is None or keys[order[0]] > best_key:
            best, best_key = xs[order[0]], keys[order[0]]
        history.append({"iteration": it, "best_success": keys[order[0]][0], "mean_success": float(np.mean([k[0] for k in keys])),
                        "seconds": time.perf_counter() - t0})
        log(json.dumps({"subset": subset, **history[-1]}))
    params = to_params(best)
    measured = measured_configs(pool, measure, seed)
    learned = _score(params, measured, seed + 1)
    untrained = _score(default_params(), measured, seed + 1)
    return {"subset": subset, "world": WORLD_VERSION, "params": params, "cpu_seconds": round(time.perf_counter() - t0, 1),
            "measured_on": len(measured), "subset_configs": len(pool),
            "success": {"learned": round(learned[0], 4), "untrained": round(untrained[0], 4)},
            "final_distance": {"learned": round(learned[1], 4), "untrained": round(untrained[1], 4)},
            "cem": {"iterations": iterations, "population": population, "configs": configs, "seed": seed},
            "history": history}


LIBRARY_FORMAT = "vglb-push-library"


def read_library_file(path) -> dict | None:
    """A push library file's content (None when there is none yet), or a VglbError: a file that
    is not a push library is never written over."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        lib = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise VglbError(f"{path} is not a readable push library file ({err}); give another --out") from None
    if not isinstance(lib, dict) or lib.get("format") != LIBRARY_FORMAT or not isinstance(lib.get("behaviors"), dict):
        raise VglbError(f"{path} is not a push library file (format {LIBRARY_FORMAT!r}); give another --out")
    return lib


def save_behavior(entry: dict, path) -> Path:
    """Add (or replace) one behavior in a push library file."""
    path = Path(path)
    lib = read_library_file(path) or {"format": LIBRARY_FORMAT, "version": 1, "behaviors": {}}
    lib["behaviors"][behavior_name(entry["subset"])] = entry
    lib["behaviors"] = dict(sorted(lib["behaviors"].items()))
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(lib, indent=1))
    return path
