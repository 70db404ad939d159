"""`vglb train-planner --kind dexnet`: the GQ-CNN's analytic dataset, its training, and its
fine-tuning on executed grasps (vglb.baselines.gqcnn says what each is).

Everything lands under DATA (one .npz per config and stage, written whole, so an interrupted
run resumes where it stopped) and the checkpoint at OUT:

    DATA/analytic/<config id>.npz   crops, tips, quality of the grasps sampled on that config
    DATA/executed/<config id>.npz   crops, tips, success of the grasps run there (fine-tuning)
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from vglb.baselines.gqcnn import (ROBUST, GQCNN, HeightMap, RayCaster, TopDownGrasp, antipodal_candidates,
                                  cem_plan, load_planner, robust_quality, save_planner)
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.errors import ObjectNotSeen, VglbError, check_int
from vglb.jobs import Runner
from vglb.objects.catalogue import TRAIN_SPLITS, Config, catalogue
from vglb.paths import atomic_path
from vglb.perception.views import TRAINING_RANGES, sample_views
from vglb.tasks import cached_env
from vglb.world import TABLE_TOP

GRASPS_PER_CONFIG = 100  # antipodal samples labelled per config
OFF_OBJECT = 10          # and uniform grasps around it, most of them misses
VIEWS = 3                # cameras per config, drawn from the training ranges (as the labels' views)
EXECUTED = 3             # fine-tuning: the planner's own choice and two of its samples, run
IMAGE_SIZE = 128
EXECUTE_REPEAT = 500     # rollout seeds: repeat indices no label collection or evaluation uses


@dataclass(frozen=True)
class PlannerJob:
    out: str
    data: str
    splits: tuple = (("train-xl", 520), ("train-everyday", 100))
    epochs: int = 2
    finetune_epochs: int = 2
    max_examples: int = 24000  # analytic examples per epoch (balanced), for this CPU's budget
    executed: bool = True
    seed: int = 0
    runner: Runner = Runner()

    def __post_init__(self):
        for split, n in self.splits:
            if split not in TRAIN_SPLITS:
                raise VglbError(f"the planner trains on training splits ({', '.join(TRAIN_SPLITS)}), not {split!r}")
            check_int(f"--splits {split}", n, 1)
        check_int("--epochs", self.epochs, 1)
        check_int("--finetune-epochs", self.finetune_epochs, 0)
        check_int("--max-examples", self.max_examples, 2)
        check_int("--seed", self.seed, 0, 2**32 - 1)

    def configs(self) -> list[Config]:
        return [c for split, n in self.splits for c in catalogue("grasp", split)[:n]]


def _views(cfg: Config, rng) -> tuple:
    env = cached_env("grasp", cfg.split, IMAGE_SIZE)
    env.reset(seed=0, options={"config": cfg})
    views = sample_views(rng, VIEWS, **TRAINING_RANGES)
    return env, views, HeightMap.from_views(env.observe_views(views))


def analytic_config(job: dict) -> dict:
    """The labelled grasps of one config (a worker's job: a pure function of it)."""
    cfg = Config.from_dict(job["config"])
    rng = np.random.default_rng([int(cfg.id, 16) % 2**32, job["seed"], 1])
    try:
        env, _, hm = _views(cfg, rng)
    except ObjectNotSeen:
        return {"config_id": cfg.id, "grasps": np.zeros((0, 4))}
    g = antipodal_candidates(hm, rng, GRASPS_PER_CONFIG)
    pts = env.object_points()
    lo, hi = pts[:, :2].min(0) - 0.03, pts[:, :2].max(0) + 0.03
    off = np.column_stack([rng.uniform(lo, hi, (OFF_OBJECT, 2)), rng.uniform(0, np.pi, OFF_OBJECT),
                           rng.uniform(0.002, max(0.003, pts[:, 2].max() - TABLE_TOP), OFF_OBJECT)])
    g = np.concatenate([g, off])
    q = robust_quality(RayCaster(env), g, rng)
    return {"config_id": cfg.id, "grasps": g, "crops": hm.crops(g).astype(np.float16), "tips": g[:, 3], "quality": q}


_MODEL: dict = {}


def executed_config(job: dict) -> dict:
    """The planner's own choice and two of its antipodal samples on one config, executed."""
    cfg = Config.from_dict(job["config"])
    if job["model"] not in _MODEL:
        _MODEL[job["model"]] = load_planner(job["model"])[0]
    model = _MODEL[job["model"]]
    rng = np.random.default_rng([int(cfg.id, 16) % 2**32, job["seed"], 2])
    try:
        env, views, hm = _views(cfg, rng)
    except ObjectNotSeen:
        return {"config_id": cfg.id, "grasps": np.zeros((0, 4))}
    best, _ = cem_plan(model, hm, rng)
    cands = antipodal_candidates(hm, rng, 50)
    if best is None:
        return {"config_id": cfg.id, "grasps": np.zeros((0, 4))}
    extra = rng.choice(len(cands), min(EXECUTED - 1, len(cands)), replace=False) if len(cands) else []
    picks = [best] + [cands[i] for i in extra]
    g = np.array(picks)
    ok = []
    for k, grasp in enumerate(g):
        r = run_rollout(env, TopDownGrasp(grasp), cfg, rollout_seed(cfg.id, "dexnet", EXECUTE_REPEAT + k),
                        source="multiview", views=views, early_end=True)
        ok.append(r.success)
    return {"config_id": cfg.id, "grasps": g, "crops": hm.crops(g).astype(np.float16), "tips": g[:, 3],
            "success": np.array(ok, float)}


def _collect(fn, stage: Path, configs: list[Config], extra: dict, runner: Runner, what: str) -> None:
    stage.mkdir(parents=True, exist_ok=True)
    jobs = [{"config": c.to_dict(), **extra} for c in configs if not (stage / f"{c.id}.npz").exists()]
    bar = tqdm(total=len(configs), initial=len(configs) - len(jobs), unit="config", desc=what, dynamic_ncols=True)
    for result in runner.map(fn, jobs):
        with atomic_path(stage / f"{result['config_id']}.npz") as tmp:
            with open(tmp, "wb") as f:
                np.savez(f, **{k: v for k, v in result.items() if k != "config_id"})
        bar.update(1)
    bar.close()


def _load(stage: Path, configs: list[Config], label: str) -> tuple:
    crops, tips, y, group = [], [], [], []
    for i, c in enumerate(configs):
        d = np.load(stage / f"{c.id}.npz")
        if len(d["grasps"]):
            crops.append(d["crops"]), tips.append(d["tips"]), y.append(d[label]), group.append(np.full(len(d["tips"]), i))
    return (np.concatenate(crops).astype(np.float32), np.concatenate(tips).astype(np.float32),
            np.concatenate(y), np.concatenate(group))


def _augment(crops: torch.Tensor, rng: np.random.Generator) -> torch.Tensor:
    """A parallel-jaw grasp is the same grasp turned 180 degrees, and of the mirrored object."""
    if rng.random() < 0.5:
        crops = torch.flip(crops, (1, 2))
    if rng.random() < 0.5:
        crops = torch.flip(crops, (2,))
    return crops


def fit(model: GQCNN, crops, tips, labels, epochs: int, lr: float, rng: np.random.Generator,
        per_epoch: int | None = None, batch: int = 128, val=None) -> list[dict]:
    """Cross-entropy on binary labels, each epoch a class-balanced draw of `per_epoch` examples
    (all of them when None); `val`: (crops, tips, labels) scored after each epoch."""
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    pos, neg = np.flatnonzero(labels > 0.5), np.flatnonzero(labels <= 0.5)
    history = []
    for epoch in range(epochs):
        model.train()
        if per_epoch is None or not len(pos) or not len(neg):
            idx = rng.permutation(len(labels))
        else:
            half = per_epoch // 2
            idx = rng.permutation(np.concatenate([rng.choice(pos, half), rng.choice(neg, half)]))
        t0, total = time.time(), 0.0
        for i in range(0, len(idx), batch):
            b = idx[i:i + batch]
            x = _augment(torch.as_tensor(crops[b]), rng)
            loss = torch.nn.functional.cross_entropy(model(x, torch.as_tensor(tips[b])),
                                                     torch.as_tensor((labels[b] > 0.5).astype(np.int64)))
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(b)
        row = {"epoch": epoch, "loss": round(total / len(idx), 4), "seconds": round(time.time() - t0, 1)}
        if val is not None:
            row.update(evaluate_split(model, *val))
        history.append(row)
        print(json.dumps(row), flush=True)
    model.eval()
    return history


def evaluate_split(model: GQCNN, crops, tips, labels) -> dict:
    with torch.no_grad():
        p = np.concatenate([torch.softmax(model(torch.as_tensor(crops[i:i + 512]), torch.as_tensor(tips[i:i + 512])),
                                          1)[:, 1].numpy() for i in range(0, len(labels), 512)])
    y = labels > 0.5
    acc = float(((p > 0.5) == y).mean())
    tpr = float((p[y] > 0.5).mean()) if y.any() else float("nan")
    tnr = float((p[~y] <= 0.5).mean()) if (~y).any() else float("nan")
    return {"val_accuracy": round(acc, 4), "val_balanced": round((tpr + tnr) / 2, 4), "val_n": int(len(y))}


def train_planner(job: PlannerJob) -> dict:
    torch.manual_seed(job.seed)
    rng = np.random.default_rng(job.seed)
    data, out = Path(job.data), Path(job.out)
    configs = job.configs()
    t0 = time.time()
    _collect(analytic_config, data / "analytic", configs, {"seed": job.seed}, job.runner, "analytic labels")
    crops, tips, q, group = _load(data / "analytic", configs, "quality")
    held = rng.random(len(configs)) < 0.1  # whole configs held out, for the validation figures
    val = held[group]
    model = GQCNN()
    model.norm.copy_(torch.tensor([crops[~val].mean(), crops[~val].std() + 1e-6, tips[~val].mean(),
                                   tips[~val].std() + 1e-6]))
    labels = (q >= ROBUST).astype(float)
    info = {"configs": len(configs), "splits": [list(s) for s in job.splits], "analytic_examples": int(len(q)),
            "analytic_robust": round(float(labels.mean()), 4), "robust_threshold": ROBUST, "seed": job.seed}
    info["analytic_history"] = fit(model, crops[~val], tips[~val], labels[~val], job.epochs, 1e-3, rng,
                                   per_epoch=job.max_examples, val=(crops[val], tips[val], labels[val]))
    save_planner(out, model, info)
    if job.executed and job.finetune_epochs:
        _collect(executed_config, data / "executed", configs, {"seed": job.seed, "model": str(out.resolve())},
                 job.runner, "executed grasps")
        ec, et, ok, eg = _load(data / "executed", configs, "success")
        ev = held[eg]
        info.update(executed_examples=int(len(ok)), executed_success=round(float(ok.mean()), 4),
                    executed_first_choice_success=round(float(ok[_first(eg)].mean()), 4))
        # the executed grasps beside as many analytic ones, so the analytic knowledge stays
        pick = rng.choice(np.flatnonzero(~val), min(int((~val).sum()), 4 * int((~ev).sum())), replace=False)
        info["finetune_history"] = fit(model, np.concatenate([ec[~ev], crops[pick]]),
                                       np.concatenate([et[~ev], tips[pick]]),
                                       np.concatenate([ok[~ev], labels[pick]]), job.finetune_epochs, 1e-4, rng,
                                       val=(ec[ev], et[ev], ok[ev]))
    info["wall_seconds"] = round(time.time() - t0, 1)  # this run's, on job.runner's workers
    info["workers"] = job.runner.workers
    save_planner(out, model, info)
    return info


def _first(group: np.ndarray) -> np.ndarray:
    """Index of each config's first executed grasp (the planner's own choice)."""
    return np.flatnonzero(np.r_[True, group[1:] != group[:-1]])
