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
from vglb.paths import atomic_path, claim_output_dir, output_lock
from vglb.perception.views import TRAINING_RANGES, sample_views
from vglb.settings import PLANNER_KINDS as KINDS
from vglb.settings import PlannerSettings
from vglb.tasks import cached_env
from vglb.world import TABLE_TOP

GRASPS_PER_CONFIG = 100  # antipodal samples labelled per config
OFF_OBJECT = 10          # and uniform grasps around it, most of them misses
VIEWS = 3                # cameras per config, drawn from the training ranges (as the labels' views)
EXECUTED = 3             # fine-tuning: the planner's own choice and two of its samples, run
IMAGE_SIZE = 128
EXECUTE_REPEAT = 500     # rollout seeds: repeat indices no label collection or evaluation uses


@dataclass(frozen=True)
class PlannerJob(PlannerSettings):
    """What `vglb train-planner` does; its fields and their defaults: vglb.settings.PlannerSettings."""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise VglbError(f"unknown planner kind {self.kind!r}; choose one of: {', '.join(KINDS)}")
        names = [split for split, _ in self.splits]
        if len(set(names)) != len(names):
            raise VglbError(f"--splits names a split twice: {', '.join(names)}")
        for split, n in self.splits:
            if split not in TRAIN_SPLITS:
                raise VglbError(f"the planner trains on training splits ({', '.join(TRAIN_SPLITS)}), not {split!r}")
            check_int(f"--splits {split}", n, 1, len(catalogue("grasp", split)))
        check_int("--epochs", self.epochs, 1)
        check_int("--finetune-epochs", self.finetune_epochs, 0)
        check_int("--max-examples", self.max_examples, 2)
        check_int("--seed", self.seed, 0, 2**32 - 1)
        check_int("--steps", self.steps, 1)
        check_int("--finetune-configs", self.finetune_configs, 1)

    def configs(self) -> list[Config]:
        return [c for split, n in self.splits for c in catalogue("grasp", split)[:n]]


def _scene(cfg: Config, rng) -> tuple:
    """The config on the table and what VIEWS cameras in the training ranges see of it."""
    env = cached_env("grasp", cfg.split, IMAGE_SIZE)
    env.reset(seed=0, options={"config": cfg})
    views = sample_views(rng, VIEWS, **TRAINING_RANGES)
    return env, views, env.observe_views(views)


def _views(cfg: Config, rng) -> tuple:
    env, views, obs = _scene(cfg, rng)
    return env, views, HeightMap.from_views(obs)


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
    bar = tqdm(total=len(configs), initial=len(configs) - len(jobs), unit="config", desc=what, dynamic_ncols=True,
               disable=not jobs)  # nothing to run: no bar
    for result in runner.map(fn, jobs):
        with atomic_path(stage / f"{result['config_id']}.npz") as tmp:
            with open(tmp, "wb") as f:
                np.savez(f, **{k: v for k, v in result.items() if k != "config_id"})
        bar.update(1)
    bar.close()


def _read_stage(path: Path) -> dict:
    """One config's labelled grasps (an .npz that _collect wrote), or a VglbError naming the file."""
    try:
        with np.load(path) as z:  # allow_pickle stays False: a pickled array is refused, never run
            return {k: z[k] for k in z.files}
    except Exception as err:
        raise VglbError(f"{path} is not readable planner data ({type(err).__name__}); delete it and run the same "
                        "command again to redo it") from err


def _load(stage: Path, configs: list[Config], label: str) -> tuple:
    crops, tips, y, group = [], [], [], []
    for i, c in enumerate(configs):
        d = _read_stage(stage / f"{c.id}.npz")
        if len(d["grasps"]):
            crops.append(d["crops"]), tips.append(d["tips"]), y.append(d[label]), group.append(np.full(len(d["tips"]), i))
    if not crops:
        raise VglbError(f"the {len(configs)} configs of --splits have no candidate grasp; give more configs")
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
    if not len(labels):  # a few configs: none held out, no validation figures
        return {"val_n": 0}
    with torch.no_grad():
        p = np.concatenate([torch.softmax(model(torch.as_tensor(crops[i:i + 512]), torch.as_tensor(tips[i:i + 512])),
                                          1)[:, 1].numpy() for i in range(0, len(labels), 512)])
    y = labels > 0.5
    acc = float(((p > 0.5) == y).mean())
    tpr = float((p[y] > 0.5).mean()) if y.any() else float("nan")
    tnr = float((p[~y] <= 0.5).mean()) if (~y).any() else float("nan")
    return {"val_accuracy": round(acc, 4), "val_balanced": round((tpr + tnr) / 2, 4), "val_n": int(len(y))}


def train_planner(job: PlannerJob) -> dict:
    data = claim_output_dir(job.data, "planner data")
    with output_lock(data, "train-planner"):  # a second one on this --data is refused
        return (_train_dexnet if job.kind == "dexnet" else _train_graspnet)(job)


def _start(job: PlannerJob) -> tuple:
    """(rng, data dir, checkpoint path, configs, start time), the torch seed set."""
    torch.manual_seed(job.seed)
    return np.random.default_rng(job.seed), Path(job.data), Path(job.out), job.configs(), time.time()


def _train_dexnet(job: PlannerJob) -> dict:
    rng, data, out, configs, t0 = _start(job)
    _collect(analytic_config, data / "analytic", configs, {"seed": job.seed}, job.runner, "analytic labels")
    crops, tips, q, group = _load(data / "analytic", configs, "quality")
    held = rng.random(len(configs)) < 0.1  # whole configs held out, for the validation figures
    val = held[group]
    if val.all():
        raise VglbError(f"the {len(configs)} configs of --splits hold no grasp to train on; give more configs")
    model = GQCNN()
    model.norm.copy_(torch.tensor([crops[~val].mean(), crops[~val].std() + 1e-6, tips[~val].mean(),
                                   tips[~val].std() + 1e-6]))
    labels = (q >= ROBUST).astype(float)
    stage = {"splits": [list(s) for s in job.splits], "seed": job.seed, "epochs": job.epochs,
             "max_examples": job.max_examples}
    analytic = data / "analytic_model.pt"  # the stage's own result: a rerun goes on from it
    previous = load_planner(analytic) if analytic.exists() else None
    if previous is not None and previous[1]["info"].get("stage") == stage:
        model, info = previous[0], previous[1]["info"]
        rng = np.random.default_rng([job.seed, 1])  # what follows draws the same on every rerun
    else:
        info = {"kind": "dexnet", "configs": len(configs), "analytic_examples": int(len(q)),
                "analytic_robust": round(float(labels.mean()), 4), "robust_threshold": ROBUST, "stage": stage}
        info["analytic_history"] = fit(model, crops[~val], tips[~val], labels[~val], job.epochs, 1e-3, rng,
                                       per_epoch=job.max_examples, val=(crops[val], tips[val], labels[val]))
        save_planner(analytic, model, info)
        rng = np.random.default_rng([job.seed, 1])
    save_planner(out, model, info)
    if job.executed and job.finetune_epochs:
        spread = sorted({int(i) for i in np.linspace(0, len(configs) - 1, min(job.finetune_configs, len(configs))).round()})
        run_on = [configs[i] for i in spread]
        _collect(executed_config, data / "executed", run_on, {"seed": job.seed, "model": str(analytic.resolve())},
                 job.runner, "executed grasps")
        ec, et, ok, eg = _load(data / "executed", run_on, "success")
        eg = np.array(spread)[eg]  # config indices, for the held-out split
        ev = held[eg]
        info.update(executed_configs=len(run_on), executed_examples=int(len(ok)), executed_success=round(float(ok.mean()), 4),
                    executed_first_choice_success=round(float(ok[_first(eg)].mean()), 4))
        # the executed grasps beside four times as many analytic ones, so the analytic knowledge stays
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


# -- 6-DoF GraspNet ---------------------------------------------------------------------------------

POSES_PER_CONFIG = 80   # antipodal hand poses sampled on the true object, in each of
POSE_ROUNDS = 4         # rounds (DATA/analytic6, analytic6_1, ...: a round's own random stream)
HARD_NEGATIVES = 20     # of them perturbed by HARD_SHIFT / HARD_TURN and labelled again
HARD_SHIFT, HARD_TURN = 0.015, np.deg2rad(15.0)
CLOUD_STORED = 1024     # cloud points kept per config (each step draws N_POINTS of them)
SAMPLER_CLOUDS, SAMPLER_GRASPS = 16, 4  # a sampler step: this many clouds, this many robust grasps on each


def analytic6_config(job: dict) -> dict:
    """One config's cloud and its labelled 6-DoF poses (a worker's job)."""
    from vglb.baselines import graspnet as N
    from vglb.perception.geometry import object_cloud

    cfg = Config.from_dict(job["config"])
    rng = np.random.default_rng([int(cfg.id, 16) % 2**32, job["seed"], 3] + ([job["round"]] if job["round"] else []))
    env, _, obs = _scene(cfg, rng)
    try:
        pts = object_cloud(obs)[0]
    except ObjectNotSeen:
        return {"config_id": cfg.id, "q": np.zeros(0)}
    ray, pieces = RayCaster(env), N.ObjectPieces(env)
    poses = N.sample_poses(ray, env.object_points().mean(0), rng, POSES_PER_CONFIG)
    for R, t in poses[:HARD_NEGATIVES]:
        v = rng.normal(0.0, HARD_TURN, 3)
        poses.append((N.axis_angle(torch.as_tensor(v[None]))[0].numpy() @ R, t + rng.normal(0.0, HARD_SHIFT, 3)))
    if not poses:
        return {"config_id": cfg.id, "q": np.zeros(0)}
    q = N.robust_quality(ray, pieces, poses, rng)
    cloud = pts[rng.choice(len(pts), CLOUD_STORED, replace=len(pts) < CLOUD_STORED)]
    return {"config_id": cfg.id, "cloud": cloud.astype(np.float32), "R": np.array([p[0] for p in poses]),
            "t": np.array([p[1] for p in poses]), "q": q}


def _train_graspnet(job: PlannerJob) -> dict:
    from vglb.baselines import graspnet as N

    rng, data, out, configs, t0 = _start(job)
    stages = [data / ("analytic6" + (f"_{r}" if r else "")) for r in range(POSE_ROUNDS)]
    for r, stage in enumerate(stages):
        _collect(analytic6_config, stage, configs, {"seed": job.seed, "round": r}, job.runner,
                 f"analytic 6-DoF labels, round {r + 1}/{POSE_ROUNDS}")
    clouds, owner, rows = [], [], []  # rows: (cloud index, R, t, robust); each round's poses with its own views' cloud
    for k, c in enumerate(configs):
        for stage in stages:
            d = _read_stage(stage / f"{c.id}.npz")
            if len(d["q"]):
                rows += [(len(clouds), R, t, q >= N.ROBUST) for R, t, q in zip(d["R"], d["t"], d["q"])]
                clouds.append(d["cloud"])
                owner.append(k)
    held = (rng.random(len(configs)) < 0.1)[owner]  # whole configs held out
    train = [r for r in rows if not held[r[0]]]
    val = [r for r in rows if held[r[0]]]
    pos = [r for r in train if r[3]]
    info = {"kind": "graspnet_6dof", "configs": len(configs), "splits": [list(s) for s in job.splits],
            "poses": len(rows), "robust": round(float(np.mean([r[3] for r in rows])), 4), "seed": job.seed,
            "steps": job.steps, "sampler_batch": [SAMPLER_CLOUDS, SAMPLER_GRASPS], "evaluator_batch": 32,
            "kl_weight": N.KL_WEIGHT, "kl_warmup": N.KL_WARMUP, "free_bits": N.FREE_BITS}
    if len(pos) < 2:
        raise VglbError(f"only {len(pos)} robust poses on {len(configs)} configs: too few to train the sampler")

    def batch(*samples, size=32):  # equal parts of each sample
        b = [s[int(k)] for s in samples for k in rng.integers(len(s), size=size // len(samples))]
        cl = np.stack([clouds[r[0]][rng.choice(CLOUD_STORED, N.N_POINTS, replace=False)] for r in b])
        centre = cl.mean(1)
        return (torch.as_tensor(cl - centre[:, None]), torch.as_tensor(np.stack([r[1] for r in b]), dtype=torch.float32),
                torch.as_tensor(np.stack([r[2] for r in b]) - centre, dtype=torch.float32),
                torch.as_tensor([float(r[3]) for r in b]))

    vae, ev = N.GraspVAE(), N.GraspEvaluator()
    opt_v, opt_e = torch.optim.Adam(vae.parameters(), 1e-3), torch.optim.Adam(ev.parameters(), 1e-3)
    history = []
    neg = [r for r in train if not r[3]]
    by_cloud: dict = {}
    for r in pos:
        by_cloud.setdefault(r[0], []).append(r)
    with_pos = sorted(by_cloud)
    for step in range(job.steps):
        # the sampler: SAMPLER_CLOUDS clouds, SAMPLER_GRASPS of each one's robust grasps
        picked = [with_pos[int(k)] for k in rng.integers(len(with_pos), size=SAMPLER_CLOUDS)]
        grasps = [by_cloud[c][int(k)] for c in picked for k in rng.integers(len(by_cloud[c]), size=SAMPLER_GRASPS)]
        cl = np.stack([clouds[c][rng.choice(CLOUD_STORED, N.N_POINTS, replace=False)] for c in picked])
        centre = cl.mean(1)
        of = np.repeat(np.arange(SAMPLER_CLOUDS), SAMPLER_GRASPS)  # each grasp's cloud in the batch
        loss_v, err, kl = N.vae_loss(vae, torch.as_tensor(cl - centre[:, None]), torch.as_tensor(of),
                                     torch.as_tensor(np.stack([r[1] for r in grasps]), dtype=torch.float32),
                                     torch.as_tensor(np.stack([r[2] for r in grasps]) - centre[of], dtype=torch.float32),
                                     N.KL_WEIGHT * min(1.0, step / max(1.0, N.KL_WARMUP * job.steps)))
        opt_v.zero_grad()
        loss_v.backward()
        opt_v.step()
        cl, R, t, y = batch(pos, neg) if neg else batch(pos)
        loss_e = torch.nn.functional.binary_cross_entropy_with_logits(ev(cl, R, t), y)
        opt_e.zero_grad()
        loss_e.backward()
        opt_e.step()
        if step % 100 == 0 or step == job.steps - 1:
            row = {"step": step, "control_point_l1": round(float(err.detach()), 4), "kl": round(float(kl.detach()), 3),
                   "evaluator_bce": round(float(loss_e.detach()), 4), "seconds": round(time.time() - t0, 1)}
            history.append(row)
            print(json.dumps(row), flush=True)
            N.save_planner(out, vae, ev, {**info, "history": history})  # a checkpoint to look at mid-way
    vae.eval(), ev.eval()
    if val:
        with torch.no_grad():
            p, y = [], []
            for i in range(0, len(val), 64):
                b = val[i:i + 64]
                cl = np.stack([clouds[r[0]][:N.N_POINTS] for r in b])
                centre = cl.mean(1)
                p.append(torch.sigmoid(ev(torch.as_tensor(cl - centre[:, None]),
                                          torch.as_tensor(np.stack([r[1] for r in b]), dtype=torch.float32),
                                          torch.as_tensor(np.stack([r[2] for r in b]) - centre, dtype=torch.float32))).numpy())
                y += [r[3] for r in b]
        p, y = np.concatenate(p), np.array(y)
        info["evaluator_val"] = {"n": int(len(y)), "accuracy": round(float(((p > 0.5) == y).mean()), 4),
                                 "balanced": round(float(((p[y] > 0.5).mean() + (p[~y] <= 0.5).mean()) / 2), 4)
                                 if y.any() and (~y).any() else None}
    info.update(history=history, wall_seconds=round(time.time() - t0, 1), workers=job.runner.workers)
    N.save_planner(out, vae, ev, info)
    return info
