"""Offline selected success of push selectors on train-xl's configs 720-899: 180 meshes that no
selector here trained on (the rule in commands.sh chooses on it). The test split is not read.
Run: .venv/bin/python results/push_training_w5/heldout_xl.py LABELS_900 CKPT ...  (writes heldout_xl.json)
"""
import json
import sys
from pathlib import Path

import numpy as np

from vglb.labels.dataset import LabelDataset
from vglb.selector.checkpoint import load_checkpoint
from vglb.selector.train import evaluate_offline

FIRST, LAST = 720, 900  # train-xl's configs held out of every training here


def main() -> None:
    data = LabelDataset(sys.argv[1])
    idx = np.arange(FIRST, LAST)
    rates = data.success_rate[idx]
    out = {"labels": sys.argv[1], "configs": f"{FIRST}-{LAST - 1}", "oracle": float(rates.max(1).mean()),
           "p11_can": float(rates[:, data.behaviors.index("p11_can")].mean()), "selectors": {}}
    for ckpt in sys.argv[2:]:
        model, meta = load_checkpoint(ckpt, task="push")
        cols = [data.behaviors.index(n) for n in meta["behaviors"]]
        row = evaluate_offline(model, data, idx, np.random.default_rng(0), (2, 5), cols)  # 2-5 of the 10 views
        out["selectors"][ckpt] = {k.replace("val_", ""): round(float(v), 4) for k, v in row.items()}
        print(ckpt, out["selectors"][ckpt], flush=True)
    print(json.dumps({k: v for k, v in out.items() if k != "selectors"}))
    (Path(__file__).parent / "heldout_xl.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
