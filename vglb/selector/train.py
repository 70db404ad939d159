"""Training the selector from behavior outcomes, and its checkpoints.

Each step draws configs from the label dataset and, per config, a random subset of its
observed views (so the selector learns from whatever cameras there are), estimates the
object box from those views as at test time, and fits multi-label binary cross-entropy
against 1[success rate >= 0.8]. A seeded tenth of the training configs is held out for
validation. Checkpoints carry the model config, the behavior names, the task and the training
history, and are written atomically after every epoch.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from vglb.errors import VglbError
from vglb.paths import atomic_path
from vglb.selector.model import Selector, SelectorConfig

CHECKPOINT_FORMAT, CHECKPOINT_VERSION = "vglb-selector", 1


def _sample(item: dict, rng: np.random.Generator, views: tuple) -> dict:
    n = item["rgb"].shape[0]
    k = int(rng.integers(views[0], min(views[1], n) + 1))
    pick = np.sort(rng.choice(n, k, replace=False))
    return {key: item[key][pick] for key in ("rgb", "depth", "mask", "K", "extrinsics")}


def train(data_dir, out, epochs: int = 20, batch: int = 8, lr: float = 1e-3, seed: int = 0,
          views: tuple = (2, 5), val_fraction: float = 0.1, soft_labels: bool = False,
          max_steps: int | None = None, log=print, config: SelectorConfig | None = None) -> dict:
    """Train a selector on a label dataset; returns the history. `out` is the checkpoint path."""
    from vglb.labels.dataset import LabelDataset

    data = LabelDataset(data_dir)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    n = len(data)
    order = rng.permutation(n)
    n_val = int(round(n * val_fraction)) if n >= 10 else 0
    val_idx, train_idx = order[:n_val], order[n_val:]
    cfg = config or SelectorConfig(n_behaviors=len(data.behaviors), task=data.manifest["task"])
    if cfg.n_behaviors != len(data.behaviors):
        raise VglbError(f"config has {cfg.n_behaviors} behaviors, the dataset {len(data.behaviors)}")
    model = Selector(cfg)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    target = torch.as_tensor(data.success_rate if soft_labels else data.labels)
    rates = torch.as_tensor(data.success_rate)
    history, step, t0 = [], 0, time.perf_counter()
    for epoch in range(epochs):
        model.train()
        perm = rng.permutation(train_idx)
        losses, hits = [], []
        for b in range(0, len(perm), batch):
            idx = perm[b:b + batch]
            logits = model([_sample(data[int(i)], rng, views) for i in idx])
            loss = F.binary_cross_entropy_with_logits(logits, target[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(float(loss.detach()))
            hits.append(rates[idx, logits.argmax(1)].mean().item())
            step += 1
            if max_steps is not None and step >= max_steps:
                break
        row = {"epoch": epoch, "steps": step, "train_loss": float(np.mean(losses)),
               "train_selected_success": float(np.mean(hits)), "seconds": time.perf_counter() - t0}
        if len(val_idx):
            row.update(evaluate_offline(model, data, val_idx, rng, views))
        history.append(row)
        log(json.dumps(row))
        save_checkpoint(out, model, data.behaviors, history, {"data": str(data_dir), "epochs": epochs, "batch": batch,
                                                              "lr": lr, "seed": seed, "views": list(views),
                                                              "soft_labels": soft_labels})
        if max_steps is not None and step >= max_steps:
            break
    return {"history": history, "train_configs": len(train_idx), "val_configs": len(val_idx), "model": model}


def offline_test(model: Selector, behaviors: list[str], data_dir, seed: int = 0, views: tuple = (2, 5)) -> dict:
    """On another label dataset (e.g. the test split): the labelled success rate of the
    selector's choice, beside the oracle's and the best fixed behavior's on those labels.
    Offline: no rollout is executed (that is `vglb evaluate`'s job)."""
    from vglb.labels.dataset import LabelDataset

    data = LabelDataset(data_dir)
    if data.behaviors != list(behaviors):
        raise VglbError(f"{data_dir} labels other behaviors than the selector scores")
    rng = np.random.default_rng(seed)
    out = evaluate_offline(model, data, np.arange(len(data)), rng, views)
    return {"selected_success": out["val_selected_success"], "loss": out["val_loss"],
            "oracle": float(data.success_rate.max(1).mean()), "best_fixed_on_these_labels": float(data.success_rate.mean(0).max()),
            "configs": len(data)}


@torch.no_grad()
def evaluate_offline(model: Selector, data, idx, rng, views) -> dict:
    """Validation loss and the labelled success rate of the behavior the selector picks."""
    model.eval()
    logits = torch.cat([model([_sample(data[int(i)], rng, views) for i in idx[b:b + 32]])
                        for b in range(0, len(idx), 32)])
    labels = torch.as_tensor(data.labels[idx])
    rates = torch.as_tensor(data.success_rate[idx])
    return {"val_loss": float(F.binary_cross_entropy_with_logits(logits, labels)),
            "val_selected_success": float(rates[torch.arange(len(idx)), logits.argmax(1)].mean())}


def save_checkpoint(path, model: Selector, behaviors: list[str], history: list, train_args: dict) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "config": model.cfg.to_dict(),
               "behaviors": list(behaviors), "state_dict": model.state_dict(), "history": history,
               "train_args": train_args}
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)


def load_checkpoint(path, task: str | None = None, behaviors: list[str] | None = None) -> tuple[Selector, dict]:
    """A selector from a checkpoint, checked against the task and behavior library it must serve."""
    path = Path(path)
    if not path.is_file():
        raise VglbError(f"checkpoint not found: {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:
        raise VglbError(f"{path} is not a readable checkpoint (corrupted or not a vglb selector): {err}") from err
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise VglbError(f"{path} is not a vglb selector checkpoint")
    if payload.get("version") != CHECKPOINT_VERSION:
        raise VglbError(f"{path} has checkpoint version {payload.get('version')}; this vglb reads {CHECKPOINT_VERSION}")
    cfg = SelectorConfig(**payload["config"])
    if task is not None and cfg.task != task:
        raise VglbError(f"{path} is a {cfg.task} selector, not {task}")
    if behaviors is not None and list(behaviors) != payload["behaviors"]:
        raise VglbError(f"{path} scores {len(payload['behaviors'])} behaviors "
                        f"({', '.join(payload['behaviors'][:3])}, ...), the library has {len(behaviors)}: "
                        "retrain it on labels of this library")
    model = Selector(cfg)
    try:
        model.load_state_dict(payload["state_dict"])
    except RuntimeError as err:
        raise VglbError(f"{path}: weights do not fit the model its config describes ({err})") from err
    model.eval()
    return model, payload
