"""Training the selector from behavior outcomes, and its checkpoints.

Each step draws configs from the label dataset and, per config, a random subset of its
observed views (so the selector learns from whatever cameras there are), estimates the
object box from those views as at test time, and fits multi-label binary cross-entropy
against 1[success rate >= 0.8]. Validation holds out a seeded tenth of the training *meshes*
(every config of a held-out mesh), so it measures what the test split asks: objects not
seen in training. The checkpoint keeps the weights of the best validation epoch; it carries
the model config, the behavior names, the task, the best fixed behavior on the training
labels and the training history, and is written atomically after every epoch.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from vglb.errors import VglbError
from vglb.paths import atomic_path, read_checkpoint
from vglb.selector.model import VIEW_ARRAYS, SelectorBase, SelectorConfig, build_selector, sample_box, turn_views

CHECKPOINT_FORMAT, CHECKPOINT_VERSION = "vglb-selector", 1
PRETRAINED_DIR = Path(__file__).resolve().parent.parent / "models"  # shipped checkpoints (see its README)


def pretrained_selector(task: str = "grasp") -> Path:
    """The shipped selector checkpoint of a task."""
    path = PRETRAINED_DIR / f"selector_{task}.pt"
    if not path.is_file():
        raise VglbError(f"no pretrained {task} selector is shipped ({path} is missing)")
    return path


def _sample(item: dict, rng: np.random.Generator, views: tuple, pool=None) -> dict:
    pool = np.arange(item["rgb"].shape[0]) if pool is None else np.asarray(pool)
    k = int(rng.integers(views[0], min(views[1], len(pool)) + 1))
    pick = np.sort(rng.choice(pool, k, replace=False))
    return {**{key: item[key][pick] for key in VIEW_ARRAYS}, "goal": item.get("goal")}


def _wrap180(deg: float) -> float:
    return (deg + 90.0) % 180.0 - 90.0


def yaw_relabelling(params: list[dict], theta: float) -> tuple:
    """Labels for the world turned by `theta` degrees about the vertical: (src, known) with
    behavior j's outcome on the turned object = behavior src[j]'s on the original, where
    known[j]. Only grasps at the box centre (alpha x, y = 0) turn with the object, their wrist
    yaw by theta (a parallel gripper repeats every 180 degrees); the others' outcomes are
    unknown (masked out of the loss)."""
    n = len(params)
    src, known = np.arange(n), np.zeros(n, bool)
    for j, p in enumerate(params):
        if "eta" not in p or p["alpha"][0] or p["alpha"][1]:
            continue
        want = _wrap180(p["eta"] - theta)
        for i, q in enumerate(params):
            if (q["alpha"], q["beta"], q["gamma"]) == (p["alpha"], p["beta"], p["gamma"]) \
                    and abs(_wrap180(q["eta"] - want)) < 1e-6:
                src[j], known[j] = i, True
    return src, known


def split_by_mesh(configs: list[dict], fraction: float, rng: np.random.Generator) -> tuple:
    """(train indices, validation indices): a `fraction` of the meshes, all their configs held out."""
    meshes = sorted({(c["category"], c["shape_seed"]) for c in configs})
    n_val = int(round(len(meshes) * fraction)) if len(meshes) >= 10 else 0
    held = {meshes[i] for i in rng.permutation(len(meshes))[:n_val]}
    val = np.array([i for i, c in enumerate(configs) if (c["category"], c["shape_seed"]) in held], int)
    train = np.array([i for i, c in enumerate(configs) if (c["category"], c["shape_seed"]) not in held], int)
    return train, val


def train(data_dir, out, epochs: int = 20, batch: int = 8, lr: float = 1e-3, seed: int = 0,
          views: tuple = (2, 5), val_fraction: float = 0.1, soft_labels: bool = False,
          max_steps: int | None = None, log=print, config: SelectorConfig | None = None,
          behaviors: list[str] | None = None, view_pool: list[int] | None = None,
          turn_augment: float = 0.0) -> dict:
    """Train a selector on a label dataset; returns the history. `out` is the checkpoint path.
    `behaviors`: the subset of the dataset's behaviors to score (default all); `view_pool`:
    which of each config's observed views training may draw from (default all);
    `turn_augment`: the fraction of samples seen with the world turned by a multiple of 30
    degrees about the vertical, their labels turned with it (see yaw_relabelling)."""
    from vglb.behaviors.base import make_behavior
    from vglb.labels.dataset import LabelDataset

    data = LabelDataset(data_dir)
    names = list(data.behaviors) if behaviors is None else list(behaviors)
    missing = [n for n in names if n not in data.behaviors]
    if missing or not names:
        raise VglbError(f"{data_dir} has no labels for behaviors {missing or '(none chosen)'}")
    cols = [data.behaviors.index(n) for n in names]
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    train_idx, val_idx = split_by_mesh(data.configs, val_fraction, rng)
    cfg = config or SelectorConfig(n_behaviors=len(names), task=data.manifest["task"])
    if cfg.n_behaviors != len(names):
        raise VglbError(f"config has {cfg.n_behaviors} behaviors, the training set {len(names)}")
    if cfg.task != data.manifest["task"]:
        raise VglbError(f"config is for {cfg.task}, {data_dir} labels {data.manifest['task']}")
    model = build_selector(cfg)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    rates = torch.as_tensor(data.success_rate[:, cols])
    target = rates if soft_labels else torch.as_tensor(data.labels[:, cols])
    best_fixed = names[int(rates.mean(0).argmax())]  # on all the training labels (a baseline's choice)
    params = [make_behavior(cfg.task, n).params() for n in names]
    turns = [(30.0 * k, *yaw_relabelling(params, 30.0 * k)) for k in range(1, 12)]
    if turn_augment and cfg.goal_frame:
        raise VglbError("--turn-augment turns the world, the goal frame undoes any turn: use one of them")
    if turn_augment and not any(known.any() for _, _, known in turns):
        raise VglbError("--turn-augment: no behavior of this library turns with the object")
    args = {"data": str(data_dir), "epochs": epochs, "batch": batch, "lr": lr, "seed": seed, "views": list(views),
            "soft_labels": soft_labels, "view_pool": view_pool, "val_fraction": val_fraction,
            "turn_augment": turn_augment,
            "best_fixed": best_fixed, "train_configs": len(train_idx), "val_configs": len(val_idx)}
    history, step, t0 = [], 0, time.perf_counter()
    best, best_state = None, None
    for epoch in range(epochs):
        model.train()
        perm = rng.permutation(train_idx)
        losses, aux_losses, hits = [], [], []
        for b in range(0, len(perm), batch):
            idx = perm[b:b + batch]
            items = [data[int(i)] for i in idx]
            samples = [_sample(it, rng, views, view_pool) for it in items]
            y, known = target[idx].clone(), torch.ones(len(idx), len(names))
            for k in range(len(idx)):
                if turn_augment and rng.random() < turn_augment:
                    theta, src, mask = turns[int(rng.integers(len(turns)))]
                    lo, hi = sample_box(samples[k])
                    samples[k] = turn_views(samples[k], theta, (lo + hi) / 2)
                    items[k] = turn_views(items[k], theta, (lo + hi) / 2)
                    y[k], known[k] = y[k, src], torch.as_tensor(mask, dtype=torch.float32)
            if cfg.aux_occupancy:
                code, feats = model.codes_and_features(samples)
                logits = model.scores(code)
                aux = model.occupancy_loss(feats, samples, items)
                aux_losses.append(float(aux.detach()))
            else:
                logits, aux = model(samples), 0.0
            if turn_augment:  # behaviors whose outcome on the turned object is unknown add nothing
                bce = F.binary_cross_entropy_with_logits(logits, y, reduction="none")
                loss = (bce * known).sum() / known.sum()
            else:
                loss = F.binary_cross_entropy_with_logits(logits, y)
            loss = loss + cfg.aux_occupancy * aux
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(float(loss.detach()))
            plain = known.all(1)  # turned samples have no label for some behaviors: not counted here
            if plain.any():
                hits.extend(rates[idx[plain.numpy()], logits[plain].argmax(1)].tolist())
            step += 1
            if max_steps is not None and step >= max_steps:
                break
        row = {"epoch": epoch, "steps": step, "train_loss": float(np.mean(losses)),
               "train_selected_success": float(np.mean(hits)), "seconds": time.perf_counter() - t0}
        if aux_losses:
            row["train_occupancy_loss"] = float(np.mean(aux_losses))
        if len(val_idx):  # the same views every epoch, so epochs compare
            row.update(evaluate_offline(model, data, val_idx, np.random.default_rng(seed + 1), views, cols, view_pool))
            key = (row["val_selected_success"], -row["val_loss"])
            if best is None or key > best:
                best, best_state = key, {k: v.detach().clone() for k, v in model.state_dict().items()}
                args["best_epoch"] = epoch
        history.append(row)
        log(json.dumps(row))
        save_checkpoint(out, model, names, history, args, state_dict=best_state)
        if max_steps is not None and step >= max_steps:
            break
    if best_state is not None:
        model.load_state_dict(best_state)
    return {"history": history, "train_configs": len(train_idx), "val_configs": len(val_idx), "model": model,
            "behaviors": names, "best_fixed": best_fixed}


def offline_test(model: SelectorBase, behaviors: list[str], data_dir, seed: int = 0, views: tuple = (2, 5)) -> dict:
    """On another label dataset (e.g. the test split): the labelled success rate of the
    selector's choice, beside the oracle's and the best fixed behavior's on those labels.
    Offline: no rollout is executed (that is `vglb evaluate`'s job)."""
    from vglb.labels.dataset import LabelDataset

    data = LabelDataset(data_dir)
    missing = [n for n in behaviors if n not in data.behaviors]
    if missing:
        raise VglbError(f"{data_dir} has no labels for behaviors the selector scores: {missing}")
    cols = [data.behaviors.index(n) for n in behaviors]
    rng = np.random.default_rng(seed)
    out = evaluate_offline(model, data, np.arange(len(data)), rng, views, cols)
    rates = data.success_rate[:, cols]
    return {"selected_success": out["val_selected_success"], "loss": out["val_loss"],
            "oracle": float(rates.max(1).mean()), "best_fixed_on_these_labels": float(rates.mean(0).max()),
            "configs": len(data)}


@torch.no_grad()
def evaluate_offline(model: SelectorBase, data, idx, rng, views, cols=None, view_pool=None) -> dict:
    """Validation loss and the labelled success rate of the behavior the selector picks."""
    model.eval()
    cols = list(range(len(data.behaviors))) if cols is None else cols
    logits = torch.cat([model([_sample(data[int(i)], rng, views, view_pool) for i in idx[b:b + 32]])
                        for b in range(0, len(idx), 32)])
    labels = torch.as_tensor(data.labels[idx][:, cols])
    rates = torch.as_tensor(data.success_rate[idx][:, cols])
    return {"val_loss": float(F.binary_cross_entropy_with_logits(logits, labels)),
            "val_selected_success": float(rates[torch.arange(len(idx)), logits.argmax(1)].mean())}


def save_checkpoint(path, model: SelectorBase, behaviors: list[str], history: list, train_args: dict,
                    state_dict: dict | None = None) -> None:
    """`state_dict` defaults to the model's (training passes its best epoch's)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = state_dict if state_dict is not None else model.state_dict()
    payload = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "config": model.cfg.to_dict(),
               "behaviors": list(behaviors), "state_dict": state, "history": history,
               "train_args": train_args}
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)


def load_checkpoint(path, task: str | None = None, behaviors: list[str] | None = None) -> tuple[SelectorBase, dict]:
    """A selector from a checkpoint, checked against the task and behavior library it must serve."""
    path = Path(path)
    return selector_from_payload(read_checkpoint(path, "vglb selector"), path, task, behaviors)


def selector_from_payload(payload, path, task: str | None = None, behaviors: list[str] | None = None) -> tuple:
    """load_checkpoint's checks and model on an already-read checkpoint dict (`path` names it in errors)."""
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise VglbError(f"{path} is not a vglb selector checkpoint")
    if payload.get("version") != CHECKPOINT_VERSION:
        raise VglbError(f"{path} has checkpoint version {payload.get('version')}; this vglb reads {CHECKPOINT_VERSION}")
    try:
        cfg = SelectorConfig(**payload["config"])
    except TypeError as err:
        raise VglbError(f"{path} has a selector config this vglb does not know ({err})") from err
    if task is not None and cfg.task != task:
        raise VglbError(f"{path} is a {cfg.task} selector, not {task}")
    scored = payload.get("behaviors", [])
    if len(scored) != cfg.n_behaviors:
        raise VglbError(f"{path} names {len(scored)} behaviors but its model scores {cfg.n_behaviors}")
    unknown = [n for n in scored if behaviors is not None and n not in behaviors]
    if unknown:
        raise VglbError(f"{path} scores {len(scored)} behaviors, {len(unknown)} of them not in the library of "
                        f"{len(behaviors)} ({', '.join(unknown[:3])}, ...): retrain it on labels of this library")
    model = build_selector(cfg)
    try:
        model.load_state_dict(payload["state_dict"])
    except RuntimeError as err:
        raise VglbError(f"{path}: weights do not fit the model its config describes ({err})") from err
    model.eval()
    return model, payload
