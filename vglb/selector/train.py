"""Training the selector from behavior outcomes.

Each step draws configs from the label dataset and, per config, a random subset of its
observed views (so the selector learns from whatever cameras there are), estimates the
object box from those views as at test time, and fits multi-label binary cross-entropy
against 1[success rate >= 0.8]. Validation holds out a seeded tenth of the training *meshes*
(every config of a held-out mesh), so it measures what the test split asks: objects not
seen in training. The checkpoint keeps the weights of the best validation epoch; it carries
the model config, the behavior names, the task, the best fixed behavior on the training
labels and the training history, and is written atomically after every epoch
(vglb.selector.checkpoint).
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from vglb.behaviors.base import behavior_names, make_behavior
from vglb.errors import VglbError, check_float, check_int
from vglb.jobs import torch_device
from vglb.labels.dataset import LabelDataset, open_labels, read_manifest
from vglb.objects.user_meshes import EXTERNAL_TEST_SET, is_external_test_mesh
from vglb.selector.calibration import apply_isotonic, expected_calibration_error, fit_isotonic, fit_temperature, sigmoid
from vglb.selector.checkpoint import load_checkpoint, save_checkpoint
from vglb.selector.retry import failure_evidence
from vglb.settings import TrainSettings
from vglb.selector.model import (VIEW_ARRAYS, SelectorBase, SelectorConfig, build_selector, preset, sample_box,
                                 turn_views)
from vglb.tasks import task_spec

def _sample(item: dict, rng: np.random.Generator, views: tuple, pool=None) -> dict:
    pool = np.arange(item["rgb"].shape[0]) if pool is None else np.asarray(pool)
    k = int(rng.integers(views[0], min(views[1], len(pool)) + 1))
    pick = np.sort(rng.choice(pool, k, replace=False))
    return {**{key: item[key][pick] for key in VIEW_ARRAYS}, "goal": item.get("goal")}


def consistency_loss(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """How far one config's codes from two view draws (rows of a and b) lie apart, over how far
    different configs' codes do (the evaluation's code distance ratio, squared distances): 0 for
    identical draws. With one config, the plain squared distance."""
    same = (a - b).pow(2).sum(1).mean()
    if len(a) < 2:
        return same
    d = (a[:, None] - b[None]).pow(2).sum(-1)
    other = d[~torch.eye(len(a), dtype=torch.bool, device=d.device)].mean()
    return same / other.clamp(min=1e-6)


def yaw_relabelling(behaviors: list, theta: float) -> tuple:
    """Labels for the world turned by `theta` degrees about the vertical: (src, known) with
    behavior j's outcome on the turned object = behavior src[j]'s on the original, where
    known[j] (the library says which behavior turns into which: Behavior.turned); the others'
    outcomes are unknown (masked out of the loss)."""
    names = [b.name for b in behaviors]
    src, known = np.arange(len(names)), np.zeros(len(names), bool)
    for j, b in enumerate(behaviors):
        twin = b.turned(theta)
        if twin in names:
            src[j], known[j] = names.index(twin), True
    return src, known


MIN_MESHES_FOR_VALIDATION = 10  # fewer: every mesh is trained on, none held out


def split_by_mesh(configs: list[dict], fraction: float, rng: np.random.Generator) -> tuple:
    """(train indices, validation indices): a `fraction` of the meshes, all their configs held out.
    A mesh is its category and shape seed, and for a user mesh (`vglb collect --meshes`) its content."""
    def mesh(c: dict) -> tuple:
        return c["category"], c["shape_seed"], (c.get("mesh") or {}).get("sha1") or ""

    keys = [mesh(c) for c in configs]
    meshes = sorted(set(keys))
    n_val = int(round(len(meshes) * fraction)) if len(meshes) >= MIN_MESHES_FOR_VALIDATION else 0
    held = {meshes[i] for i in rng.permutation(len(meshes))[:n_val]}
    val = np.array([i for i, k in enumerate(keys) if k in held], int)
    train = np.array([i for i, k in enumerate(keys) if k not in held], int)
    return train, val


@dataclass(frozen=True)
class TrainJob(TrainSettings):
    """What `vglb train` does. `behaviors`: the library's behaviors to score ("all", "top": the
    grasp library's top grasps, or a list of names); `views`: how many of a config's observed
    views a sample draws (min, max); `view_pool`: which of them it may draw from (default all);
    `turn_augment`: the fraction of samples seen with the world turned by a multiple of 30
    degrees about the vertical, their labels turned with it (see yaw_relabelling);
    `consistency`: the weight of consistency_loss between two view draws of each sample (both
    draws' labels fitted too); `limit`:
    only the first N configs of the labels (a learning curve's point: train-xl's prefixes span
    the categories evenly). `data`: one label directory, or several trained on as one. Its fields
    and their defaults: vglb.settings.TrainSettings."""

    def __post_init__(self):
        task_spec(self.task)
        if self.limit is not None:
            check_int("--limit", self.limit, 1)
        check_int("--epochs", self.epochs, 1)
        check_int("--batch", self.batch, 1, 4096)
        check_float("--lr", self.lr, 0.0, 10.0, lo_open=True)
        check_int("--seed", self.seed, 0, 2**32 - 1)
        lo, hi = (check_int("--min-views", self.views[0], 1, 30), check_int("--max-views", self.views[1], 1, 30))
        if lo > hi:
            raise VglbError(f"--min-views ({lo}) must not exceed --max-views ({hi})")
        check_float("validation fraction", self.val_fraction, 0.0, 0.5)
        if self.max_steps is not None:
            check_int("max steps", self.max_steps, 1)
        check_float("--aux-occupancy", self.aux_occupancy, 0.0, 100.0)
        check_float("--turn-augment", self.turn_augment, 0.0, 1.0)
        check_float("--consistency", self.consistency, 0.0, 100.0)
        if self.behaviors == "top" and not self.behavior_names():
            raise VglbError(f"--behaviors top: the {self.task} library has no top grasps (behaviors whose "
                            "params say top_grasp)")
        if isinstance(self.behaviors, str) and self.behaviors not in ("all", "top"):
            raise VglbError(f"--behaviors must be all, top or a list of names, got {self.behaviors!r}")
        if not isinstance(self.behaviors, str):
            object.__setattr__(self, "behaviors", tuple(self.behaviors))
        if self.view_pool is not None:
            object.__setattr__(self, "view_pool", tuple(int(i) for i in self.view_pool))
        if not isinstance(self.data, (str, Path)):
            several = tuple(str(d) for d in self.data)
            object.__setattr__(self, "data", several if len(several) > 1 else several[0])
        data = (self.data,) if isinstance(self.data, (str, Path)) else self.data
        for name, path in [("--data", d) for d in data] + [("--test-data", self.test_data)]:
            if path is not None:
                read_manifest(path)  # a clear error now, not after training
        if self.test_data is not None:
            check_test_data(self.test_data, self.task)

    def behavior_names(self) -> list[str]:
        names = behavior_names(self.task)
        if self.behaviors == "top":
            return [n for n in names if make_behavior(self.task, n).params().get("top_grasp")]
        return names if self.behaviors == "all" else list(self.behaviors)


def train(job: TrainJob, log=print) -> dict:
    """Train a selector on a label dataset; returns the history (the checkpoint is job.out)."""
    data_dir, out, epochs, batch, seed, views = job.data, job.out, job.epochs, job.batch, job.seed, job.views
    soft_labels, max_steps, view_pool, turn_augment = job.soft_labels, job.max_steps, job.view_pool, job.turn_augment
    device = torch_device(job.device)
    data = open_labels(data_dir)
    if data.manifest["task"] != job.task:
        raise VglbError(f"{data.path} labels {data.manifest['task']}, not {job.task}")
    names = list(data.behaviors) if job.behaviors == "all" else job.behavior_names()
    missing = [n for n in names if n not in data.behaviors]
    if missing or not names:
        raise VglbError(f"{data_dir} has no labels for behaviors {missing or '(none chosen)'}")
    cols = [data.behaviors.index(n) for n in names]
    _refuse_external_test_meshes(data, data_dir)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    train_idx, val_idx = split_by_mesh(data.configs[:job.limit], job.val_fraction, rng)
    cfg = preset(job.config, len(names), job.task, encoder=job.encoder, aux_occupancy=job.aux_occupancy,
                 goal_frame=job.goal_frame)
    model = build_selector(cfg).to(device)
    opt = torch.optim.Adam(model.parameters(), lr=job.lr)
    rates = torch.as_tensor(data.success_rate[:, cols])
    target = rates if soft_labels else torch.as_tensor(data.labels[:, cols])
    best_fixed = names[int(rates[:job.limit].mean(0).argmax())]  # on all the training labels used (a baseline's choice)
    prior = behavior_prior(data.configs[:job.limit], rates[:job.limit].numpy(), names)
    evidence = training_failure_evidence(data, cols, names, job.limit)
    library = [make_behavior(cfg.task, n) for n in names]
    turns = [(30.0 * k, *yaw_relabelling(library, 30.0 * k)) for k in range(1, 12)]
    if turn_augment and cfg.goal_frame:
        raise VglbError("--turn-augment turns the world, the goal frame undoes any turn: use one of them")
    if turn_augment and not any(known.any() for _, _, known in turns):
        raise VglbError("--turn-augment: no behavior of this library turns with the object")
    args = {"data": list(data_dir) if isinstance(data_dir, tuple) else str(data_dir), "epochs": epochs, "batch": batch,
            "lr": job.lr, "seed": seed, "views": list(views),
            "soft_labels": soft_labels, "view_pool": list(view_pool) if view_pool is not None else None,
            "val_fraction": job.val_fraction,
            "turn_augment": turn_augment, "consistency": job.consistency,
            "best_fixed": best_fixed, "behavior_prior": prior, "failure_evidence": evidence,
            "train_configs": len(train_idx), "val_configs": len(val_idx),
            "job": {k: list(v) if isinstance(v, tuple) else str(v) if isinstance(v, Path) else v
                    for k, v in asdict(job).items()}}
    history, step, t0 = [], 0, time.perf_counter()
    best, best_state = None, None
    for epoch in range(epochs):
        model.train()
        perm = rng.permutation(train_idx)
        losses, aux_losses, cons_losses, hits = [], [], [], []
        for b in range(0, len(perm), batch):
            idx = perm[b:b + batch]
            items = [data[int(i)] for i in idx]
            samples = [_sample(it, rng, views, view_pool) for it in items]
            twins = [_sample(it, rng, views, view_pool) for it in items] if job.consistency else []
            y, known = target[idx].clone(), torch.ones(len(idx), len(names))
            for k in range(len(idx)):
                if turn_augment and rng.random() < turn_augment:
                    theta, src, mask = turns[int(rng.integers(len(turns)))]
                    lo, hi = sample_box(samples[k])
                    samples[k] = turn_views(samples[k], theta, (lo + hi) / 2)
                    if twins:
                        twins[k] = turn_views(twins[k], theta, (lo + hi) / 2)
                    items[k] = turn_views(items[k], theta, (lo + hi) / 2)
                    y[k], known[k] = y[k, src], torch.as_tensor(mask, dtype=torch.float32)
            y, known = y.to(device), known.to(device)
            if cfg.aux_occupancy:
                code, feats = model.codes_and_features(samples)
                aux = model.occupancy_loss(feats, samples, items)
                aux_losses.append(float(aux.detach()))
            else:
                code, aux = model.codes(samples), 0.0
            logits = model.scores(code)
            cons = 0.0
            if twins:  # the twin draws' labels are fitted as well: they are samples too
                twin_code = model.codes(twins)
                cons = consistency_loss(code, twin_code)
                cons_losses.append(float(cons.detach()))
                y, known, logits = torch.cat([y, y]), torch.cat([known, known]), torch.cat([logits, model.scores(twin_code)])
            if turn_augment:  # behaviors whose outcome on the turned object is unknown add nothing
                bce = F.binary_cross_entropy_with_logits(logits, y, reduction="none")
                loss = (bce * known).sum() / known.sum()
            else:
                loss = F.binary_cross_entropy_with_logits(logits, y)
            loss = loss + cfg.aux_occupancy * aux + job.consistency * cons
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(float(loss.detach()))
            plain = known[:len(idx)].all(1).cpu()  # turned samples have no label for some behaviors: not counted here
            if plain.any():
                hits.extend(rates[idx[plain.numpy()], logits[:len(idx)].detach().cpu()[plain].argmax(1)].tolist())
            step += 1
            if max_steps is not None and step >= max_steps:
                break
        row = {"epoch": epoch, "steps": step, "train_loss": float(np.mean(losses)),
               "train_selected_success": float(np.mean(hits)), "seconds": time.perf_counter() - t0}
        if aux_losses:
            row["train_occupancy_loss"] = float(np.mean(aux_losses))
        if cons_losses:
            row["train_consistency_loss"] = float(np.mean(cons_losses))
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
    if len(val_idx):
        args["calibration"] = _calibration(model, data, val_idx, cols, seed, views, view_pool)
        log(json.dumps({"calibration": args["calibration"]}))
        save_checkpoint(out, model, names, history, args, state_dict=best_state)
    return {"history": history, "train_configs": len(train_idx), "val_configs": len(val_idx), "model": model,
            "behaviors": names, "best_fixed": best_fixed}


def behavior_prior(configs: list[dict], rates: np.ndarray, names: list[str]) -> dict:
    """How robust each behavior was on the training labels: its mean success rate over all of
    them and per category (vglb.evaluation.evaluate.oracle_choice breaks ties with it)."""
    def row(sel) -> dict:
        return {n: round(float(v), 4) for n, v in zip(names, rates[sel].mean(0))}
    cats = np.array([c["category"] for c in configs])
    return {"all": row(slice(None)), "category": {str(c): row(cats == c) for c in sorted(set(cats))}}


def training_failure_evidence(data, cols: list[int], names: list[str], limit: int | None = None) -> dict:
    """What a failed try says about the other behaviors, on the training labels (the informed
    retry's evidence, vglb.selector.retry)."""
    fractions = {r: f[:limit][:, cols] for r, f in data.failure_fractions.items()}
    return failure_evidence(data.success_rate[:limit][:, cols], fractions, names)


def check_test_data(data_dir, task: str) -> None:
    """--test-data as offline_test will read it, checked before any training: finalised labels
    of `task` whose observations can be read."""
    data = LabelDataset(data_dir)
    if data.manifest["task"] != task:
        raise VglbError(f"--test-data {data_dir} labels {data.manifest['task']}, not {task}")
    unknown = [n for n in data.behaviors if n not in behavior_names(task)]
    if unknown:
        raise VglbError(f"--test-data {data_dir} labels behaviors the {task} library does not have: {unknown[:3]}")
    if len(data):
        data[0]  # its observations open and read (a damaged file names itself)


def offline_test(model: SelectorBase, behaviors: list[str], data_dir, seed: int = 0, views: tuple = (2, 5)) -> dict:
    """On another label dataset (e.g. the test split): the labelled success rate of the
    selector's choice, beside the oracle's and the best fixed behavior's on those labels.
    Offline: no rollout is executed (that is `vglb evaluate`'s job)."""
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


CALIBRATION_DRAWS = 8  # view draws per held-out config for the chosen behavior's isotonic map


def _calibration(model, data, val_idx, cols, seed: int, views, view_pool) -> dict:
    """On the held-out meshes: the temperature on every behavior's success rate (the validation
    views of training: seed + 1), the chosen behavior's ECE there before and after it; then
    the isotonic map from the chosen behavior's tempered probability to its success rate, over
    CALIBRATION_DRAWS further view draws per config (seeds seed + 2 ...), and its ECE on those
    same draws (in-sample: the test split's ECE is the evaluation's)."""
    logits = _logits(model, data, val_idx, np.random.default_rng(seed + 1), views, view_pool).numpy()
    y = data.success_rate[val_idx][:, cols]
    t = fit_temperature(logits, y)
    pick = np.arange(len(val_idx)), logits.argmax(1)
    p, hit = [], []
    for k in range(CALIBRATION_DRAWS):
        z = _logits(model, data, val_idx, np.random.default_rng(seed + 2 + k), views, view_pool).numpy()
        chosen = np.arange(len(val_idx)), z.argmax(1)
        p.append(sigmoid(z[chosen] / t))
        hit.append(y[chosen])
    p, hit = np.concatenate(p), np.concatenate(hit)
    iso = fit_isotonic(p, hit)
    return {"temperature": t, "fitted_on": "validation configs (held-out training meshes): every behavior's rate",
            "val_configs": len(val_idx),
            "val_ece_chosen_before": expected_calibration_error(sigmoid(logits[pick]), y[pick]),
            "val_ece_chosen_after": expected_calibration_error(sigmoid(logits[pick] / t), y[pick]),
            "isotonic": iso, "isotonic_fitted_on": f"the chosen behavior's rate on the validation configs, "
                                                   f"{CALIBRATION_DRAWS} view draws each",
            "val_ece_chosen_tempered_draws": expected_calibration_error(p, hit),
            "val_ece_chosen_isotonic_in_sample": expected_calibration_error(apply_isotonic(iso, p), hit)}


def calibrate(ckpt, out, data_dir=None, log=print) -> dict:
    """(Re)fit the calibration of a trained selector (one trained before calibration, or before
    the isotonic map, existed): the same held-out meshes its training split off (recomputed from
    its recorded data, seed and fraction), the model unchanged; written to `out` with
    train_args.calibration replaced."""
    model, meta = load_checkpoint(ckpt)
    args = meta["train_args"]
    data = open_labels(data_dir or args["data"])
    missing = [n for n in meta["behaviors"] if n not in data.behaviors]
    if missing:
        raise VglbError(f"{data.path} has no labels for {missing[0]}: give the labels {ckpt} was trained on")
    seed, job = args["seed"], args.get("job", {})
    _, val_idx = split_by_mesh(data.configs[:job.get("limit")], args["val_fraction"], np.random.default_rng(seed))
    if not len(val_idx):
        raise VglbError(f"{ckpt} was trained without held-out meshes: nothing to calibrate on")
    cols = [data.behaviors.index(n) for n in meta["behaviors"]]
    view_pool = tuple(args["view_pool"]) if args.get("view_pool") else None
    calibration = _calibration(model, data, val_idx, cols, seed, tuple(args["views"]), view_pool)
    evidence = training_failure_evidence(data, cols, meta["behaviors"], job.get("limit"))
    save_checkpoint(out, model, meta["behaviors"], meta["history"],
                    {**args, "calibration": calibration, "failure_evidence": evidence})
    log(json.dumps({"calibration": calibration}))
    return calibration


def _refuse_external_test_meshes(data, data_dir) -> None:
    external = [c["id"] for c in data.configs if (c.get("mesh") or {}).get("sha1")
                and is_external_test_mesh(c["mesh"]["sha1"])]
    if external:
        raise VglbError(f"{data_dir} labels {len(external)} configs of the external test meshes ({EXTERNAL_TEST_SET}): "
                        "they are a test set only, never trained on")


def _codes(model: SelectorBase, data, idx, rng, views, view_pool=None) -> torch.Tensor:
    """The model's object codes of the configs `idx`, each from one draw of its views."""
    model.eval()
    with torch.no_grad():
        return torch.cat([model.codes([_sample(data[int(i)], rng, views, view_pool) for i in idx[b:b + 32]]).cpu()
                          for b in range(0, len(idx), 32)])


def _logits(model: SelectorBase, data, idx, rng, views, view_pool=None) -> torch.Tensor:
    """The model's scores (logits) of every behavior it ranks, on the configs `idx`."""
    with torch.no_grad():
        return model.scores(_codes(model, data, idx, rng, views, view_pool).to(model.device)).cpu()


@torch.no_grad()
def evaluate_offline(model: SelectorBase, data, idx, rng, views, cols=None, view_pool=None) -> dict:
    """Validation loss and the labelled success rate of the behavior the selector picks; with a
    second draw of every config's views, how view-invariant the code and the choice are (the
    evaluation's code distance ratio and same-choice rate, on these configs)."""
    cols = list(range(len(data.behaviors))) if cols is None else cols
    codes = _codes(model, data, idx, rng, views, view_pool)
    logits = model.scores(codes.to(model.device)).cpu()
    labels = torch.as_tensor(data.labels[idx][:, cols])
    rates = torch.as_tensor(data.success_rate[idx][:, cols])
    out = {"val_loss": float(F.binary_cross_entropy_with_logits(logits, labels)),
           "val_selected_success": float(rates[torch.arange(len(idx)), logits.argmax(1)].mean())}
    if len(idx) >= 2:
        again = _codes(model, data, idx, rng, views, view_pool)
        d = torch.cdist(codes, again)
        other = d[~torch.eye(len(idx), dtype=torch.bool)].mean()
        out["val_view_ratio"] = float(d.diagonal().mean() / other.clamp(min=1e-9))
        out["val_same_choice"] = float((model.scores(again.to(model.device)).cpu().argmax(1) == logits.argmax(1))
                                       .float().mean())
    return out


@torch.no_grad()
def growth_test(base_ckpt, grown_ckpt, data_dir, seed: int = 0, views: tuple = (2, 5)) -> dict:
    """A grown selector against the one it grew from, offline on another label dataset (the
    test split) labelling every behavior of the grown one, the same views for both: each one's
    labelled success, and where no added behavior's label beats the base's choice, how often the
    grown selector keeps that choice (the claim: old choices survive growth); where one does,
    how often it switches to an added behavior."""
    base, base_meta = load_checkpoint(base_ckpt)
    grown, grown_meta = load_checkpoint(grown_ckpt)
    added = [n for n in grown_meta["behaviors"] if n not in base_meta["behaviors"]]
    if grown_meta["behaviors"][:len(base_meta["behaviors"])] != base_meta["behaviors"] or not added:
        raise VglbError(f"{grown_ckpt} is not {base_ckpt} grown by keys (vglb train --add-to)")
    data = LabelDataset(data_dir)
    missing = [n for n in grown_meta["behaviors"] if n not in data.behaviors]
    if missing:
        raise VglbError(f"{data_dir} has no labels for behaviors the grown selector scores: {missing[:3]}")
    samples = [_sample(data[i], np.random.default_rng([seed, i]), views) for i in range(len(data))]
    rates = data.success_rate[:, [data.behaviors.index(n) for n in grown_meta["behaviors"]]]

    def picks(model) -> np.ndarray:  # both models see the same samples
        model.eval()
        return torch.cat([model(samples[b:b + 32]) for b in range(0, len(samples), 32)]).argmax(1).numpy()

    pick_base, pick_grown = picks(base), picks(grown)
    rows = np.arange(len(samples))
    n_old = len(base_meta["behaviors"])
    better = added_better(rates[:, n_old:], rates[rows, pick_base]).any(1)
    return {"configs": len(samples), "added": added,
            "base_selected_success": float(rates[rows, pick_base].mean()),
            "grown_selected_success": float(rates[rows, pick_grown].mean()),
            "oracle_base_behaviors": float(rates[:, :n_old].max(1).mean()), "oracle_grown": float(rates.max(1).mean()),
            "configs_where_added_not_better": int((~better).sum()),
            "choice_kept_where_added_not_better": float((pick_grown[~better] == pick_base[~better]).mean())
            if (~better).any() else 1.0,
            "configs_where_added_better": int(better.sum()),
            "switched_to_added_where_better": float((pick_grown[better] >= n_old).mean()) if better.any() else 0.0,
            # The old keys and encoder are the base's: a changed choice can only be an added behavior.
            "changed_to_another_old_behavior": int(((pick_grown != pick_base) & (pick_grown < n_old)).sum())}


# -- growing a trained selector by keys --------------------------------------------------------------

KEY_MARGIN = 0.5  # score units (logits): how clearly a new key wins or loses against the incumbent
KEY_WEIGHTS = (0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.0)  # tried in turn: see add_keys
KEEP_CHOICES = 0.99  # the bar: old choices kept where the new behavior is no better


def added_better(added_rates, incumbent_rate):
    """Where an added behavior is better than the incumbent (the old selector's choice): a
    strictly higher labelled success rate. One definition for growing (add_keys) and for
    judging growth (growth_test); numpy arrays or tensors, configs x added behaviors."""
    return added_rates > incumbent_rate[:, None]


def add_keys(base_ckpt, data_dirs, out, epochs: int = 200, draws: int = 4, lr: float = 0.05, seed: int = 0,
             views: tuple = (2, 5), log=print) -> dict:
    """A trained selector grown by the behaviors `data_dirs` (one label folder or several, read
    as one) label that it does not score: the object codes of every config (`draws` random view
    draws each) come from its frozen encoder, and only the new behaviors' keys are fitted on them
    (training's loss plus a margin loss against the incumbent: win where the new behavior does
    better, lose elsewhere; Adam, full batch). The encoder, the old keys and the temperature are
    carried over bit for bit; the new keys are appended, so the old behaviors keep their places."""
    t0 = time.perf_counter()
    model, meta = load_checkpoint(base_ckpt)
    data = open_labels(data_dirs)
    data_name = str(data_dirs) if isinstance(data_dirs, (str, Path)) else " + ".join(map(str, data_dirs))
    if data.manifest["task"] != model.cfg.task:
        raise VglbError(f"{data_name} labels {data.manifest['task']}, not {model.cfg.task}")
    new = [n for n in data.behaviors if n not in meta["behaviors"]]
    if not new:
        raise VglbError(f"{data_name} labels no behavior that {base_ckpt} does not already score")
    _refuse_external_test_meshes(data, data_name)
    check_int("--epochs", epochs, 1)
    check_int("draws", draws, 1, 100)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    model.eval()
    idx = np.arange(len(data))
    with torch.no_grad():
        codes = torch.cat([model.codes([_sample(data[int(i)], rng, views) for i in idx[b:b + 32]])
                           for _ in range(draws) for b in range(0, len(idx), 32)])
    cols = [data.behaviors.index(n) for n in new]
    y = torch.as_tensor(data.labels[:, cols], dtype=torch.float32).repeat(draws, 1)
    with torch.no_grad():  # the incumbent: what the selector chose before, and its score
        incumbent_score, incumbent = model.scores(codes).max(1)
    # Where the new behavior does better than the incumbent it should win, elsewhere lose: better
    # means a higher labelled rate when the data labels the old behaviors too, else its own success.
    rates = torch.as_tensor(data.success_rate, dtype=torch.float32).repeat(draws, 1)
    if all(n in data.behaviors for n in meta["behaviors"]):
        old_cols = torch.as_tensor([data.behaviors.index(n) for n in meta["behaviors"]])
        better = added_better(rates[:, cols], rates[torch.arange(len(rates)), old_cols[incumbent]])
    else:
        better = y > 0.5
    sign = torch.where(better, 1.0, -1.0)
    not_better = ~better.any(1)

    def fit(weight: float) -> tuple:
        """The new keys with the margin loss's configs where a new behavior is better weighing
        `weight` and the rest 1 - weight; how often they keep the choice where none is better and
        take it where one is, on these codes."""
        torch.manual_seed(seed)
        keys = torch.nn.Parameter(torch.randn(len(new), model.cfg.code) * 0.1)
        opt = torch.optim.Adam([keys], lr=lr)
        for _ in range(epochs):
            s_new = codes @ F.normalize(keys, dim=1).T / model.cfg.temperature
            hinge = F.relu(KEY_MARGIN - sign * (s_new - incumbent_score[:, None]))
            rank = sum(w * hinge[m].mean() for w, m in ((weight, better), (1 - weight, ~better)) if m.any())
            loss = F.binary_cross_entropy_with_logits(s_new, y) + rank
            opt.zero_grad()
            loss.backward()
            opt.step()
        with torch.no_grad():
            s_new = codes @ F.normalize(keys, dim=1).T / model.cfg.temperature
            changed = (s_new > incumbent_score[:, None]).any(1)
            kept = float((~changed[not_better]).float().mean()) if not_better.any() else 1.0
            gained = float(changed[~not_better].float().mean()) if (~not_better).any() else 0.0
        return keys, loss, kept, gained

    # A new behavior is better on few configs (g36: 3 %), so an unweighted mean teaches its key to
    # lose everywhere: the weight of those configs is the largest of KEY_WEIGHTS that still keeps
    # KEEP_CHOICES of the choices where no new behavior is better (on these training codes).
    for weight in KEY_WEIGHTS:
        keys, loss, kept, gained = fit(weight)
        if kept >= KEEP_CHOICES:
            break
    grown = build_selector(SelectorConfig(**{**model.cfg.to_dict(), "n_behaviors": model.cfg.n_behaviors + len(new)}))
    state = {k: v.clone() for k, v in model.state_dict().items()}
    state["keys"] = torch.cat([state["keys"], keys.detach()])
    grown.load_state_dict(state)
    seconds = time.perf_counter() - t0
    args = {**meta["train_args"], "added_keys": {"from": str(base_ckpt), "behaviors": new, "data": data_name,
                                                 "epochs": epochs, "draws": draws, "lr": lr, "seed": seed,
                                                 "final_loss": float(loss.detach()), "seconds": seconds,
                                                 "choice_kept_where_not_better": kept,
                                                 "chosen_where_better": gained, "better_weight": weight}}
    save_checkpoint(out, grown, list(meta["behaviors"]) + new, meta["history"], args)
    log(json.dumps({"added_keys": new, "final_loss": float(loss.detach()), "seconds": round(seconds, 1),
                    "better_weight": weight, "choice_kept_where_not_better": kept, "chosen_where_better": gained}))
    return {"model": grown, "behaviors": list(meta["behaviors"]) + new, "added": new, "seconds": seconds,
            "choice_kept_where_not_better": kept, "chosen_where_better": gained}
