"""How much of the push choice can the configuration itself predict? A probe, not a method:
a small MLP from the simulator's config (category, flip, yaw, the start offset, the goal
relative to the start, the goal's direction in the object's frame, scale) to the 25
behaviors' labels, trained on push train + train-xl labels, scored on the test labels as the
selector is offline (the labelled success of its argmax). If this ground truth, which the
visual selector never sees, cannot beat the best fixed behavior, the push choice is not
predictable from object and goal at this data size, whatever the encoder.
Run: .venv/bin/python results/push_selector/state_probe.py [TRAIN_DIR ...]  (seeds 0-4; writes
state_probe.json, or state_probe_<the folders' names>.json for other training folders)
     .venv/bin/python results/push_selector/state_probe.py --heldout TRAIN_DIR ...: no test split;
scored on the held-out meshes that `vglb train --seed S` holds out of the same folders (seeds
0-2), so it compares with a selector's validation selected success (state_probe_heldout_*.json).
"""
import json
import sys
from pathlib import Path

import numpy as np
import torch

from vglb.labels.dataset import LabelDataset
from vglb.objects.catalogue import FLIPS, MESHES
from vglb.world import WORKSPACE_CENTRE

CATEGORIES = [c for c in MESHES["train"] if c != "plate"]


def features(cfg: dict) -> np.ndarray:
    start = WORKSPACE_CENTRE[:2] + np.asarray(cfg["start_offset"])
    to_goal = np.asarray(cfg["goal"][:2]) - start
    heading = np.arctan2(to_goal[1], to_goal[0])
    yaw = np.deg2rad(cfg["yaw"])
    rel = heading - yaw  # the push's direction in the object's (turned) frame
    one = lambda options, v: [float(v == o) for o in options]  # noqa: E731
    return np.array(one(CATEGORIES, cfg["category"]) + one(list(FLIPS), cfg["flip"])
                    + [np.sin(yaw), np.cos(yaw), np.sin(2 * yaw), np.cos(2 * yaw), np.sin(rel), np.cos(rel),
                       np.sin(2 * rel), np.cos(2 * rel), *cfg["start_offset"], *to_goal, np.linalg.norm(to_goal),
                       *cfg["scale"]], np.float32)


def probe(x: torch.Tensor, y: torch.Tensor, xt: torch.Tensor, test_labels: np.ndarray, seed: int) -> dict:
    """One seed's MLP on train features x / labels y; the labelled success of its argmax on the
    test features xt, at a few epochs."""
    mu, sd = x.mean(0), x.std(0) + 1e-6
    torch.manual_seed(seed)
    net = torch.nn.Sequential(torch.nn.Linear(x.shape[1], 128), torch.nn.ReLU(), torch.nn.Linear(128, 128),
                              torch.nn.ReLU(), torch.nn.Linear(128, y.shape[1]))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-4)
    out = {}
    for epoch in range(1, 301):
        for idx in torch.randperm(len(x)).split(64):
            loss = torch.nn.functional.binary_cross_entropy_with_logits(net((x[idx] - mu) / sd), y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
        if epoch in (25, 50, 100, 300):
            with torch.no_grad():
                pick = net((xt - mu) / sd).argmax(1).numpy()
            out[epoch] = float(test_labels[np.arange(len(pick)), pick].mean())
    return out


def per_category_choice(train: list, test: LabelDataset) -> float:
    """A perfect category classifier: each test config gets its category's best behavior on
    the training labels (mean rate); the labelled success of that choice on the test split."""
    rates = np.concatenate([d.success_rate for d in train])
    cats = np.array([c["category"] for d in train for c in d.configs])
    pick = {c: int(rates[cats == c].mean(0).argmax()) for c in set(cats)}
    return float(np.mean([test.labels[i, pick[c["category"]]] for i, c in enumerate(test.configs)]))


DEFAULT_TRAIN = ["data/labels/w3/push_train", "data/labels/w3/push_train_xl360"]


def heldout(train_dirs: list) -> None:
    from vglb.labels.dataset import open_labels
    from vglb.selector.train import split_by_mesh

    data = open_labels(train_dirs)
    x_all = torch.as_tensor(np.stack([features(c) for c in data.configs]))
    y_all = torch.as_tensor(data.labels, dtype=torch.float32)
    runs = {}
    for seed in range(3):
        tr, va = split_by_mesh(data.configs, 0.1, np.random.default_rng(seed))  # TrainSettings.val_fraction
        runs[seed] = {"val_configs": len(va), "by_epoch": probe(x_all[tr], y_all[tr], x_all[va], data.labels[va], seed),
                      "val_oracle": float(data.labels[va].max(1).mean()),
                      "val_best_fixed_of_train": float(data.labels[va][:, data.labels[tr].mean(0).argmax()].mean())}
    result = {"train": train_dirs, "scored_on": "held-out meshes (vglb train's split, seeds 0-2)", "runs": runs}
    print(json.dumps(result, indent=1))
    name = "state_probe_heldout_" + "_".join(Path(d).name for d in train_dirs)
    (Path(__file__).parent / f"{name}.json").write_text(json.dumps(result, indent=1) + "\n")


def main() -> None:
    if sys.argv[1:2] == ["--heldout"]:
        return heldout(sys.argv[2:])
    train_dirs = sys.argv[1:] or DEFAULT_TRAIN
    test_dir = "data/labels/w3/push_test"
    train, test = [LabelDataset(d) for d in train_dirs], LabelDataset(test_dir)
    x = torch.as_tensor(np.stack([features(c) for d in train for c in d.configs]))
    y = torch.as_tensor(np.concatenate([d.labels for d in train]), dtype=torch.float32)
    xt = torch.as_tensor(np.stack([features(c) for c in test.configs]))
    runs = {seed: probe(x, y, xt, test.labels, seed) for seed in range(5)}
    result = {"train": train_dirs, "test": test_dir, "selected_success_by_epoch": runs,
              "mean_by_epoch": {e: float(np.mean([r[e] for r in runs.values()])) for e in runs[0]},
              "per_category_choice": per_category_choice(train, test),
              "test_oracle": float(test.labels.max(1).mean()), "test_best_fixed": float(test.labels.mean(0).max())}
    print(json.dumps(result, indent=1))
    name = "state_probe" if train_dirs == DEFAULT_TRAIN else "state_probe_" + "_".join(Path(d).name for d in train_dirs)
    (Path(__file__).parent / f"{name}.json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
