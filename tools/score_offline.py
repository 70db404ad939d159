"""Offline selected success of selectors on a slice of a label dataset: configs that none of
them trained on (e.g. train-xl's configs past those the selectors were trained on), to choose
between selectors without reading the test split. The labelled success of each one's choice
from random draws of 2-5 of each config's views (seed 0, as `vglb train --test-data`), its
code ratio and same choice between two draws, beside the slice's oracle and every behavior's
mean rate. Run:

    .venv/bin/python tools/score_offline.py LABELS --configs FIRST:LAST --out FILE.json CKPT ...
"""
import argparse
import json
from pathlib import Path

import numpy as np

from vglb.labels.dataset import LabelDataset
from vglb.selector.checkpoint import load_checkpoint
from vglb.selector.train import evaluate_offline


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("labels")
    p.add_argument("checkpoints", nargs="+")
    p.add_argument("--configs", required=True, help="FIRST:LAST, the slice of the dataset's configs")
    p.add_argument("--out", required=True)
    args = p.parse_args()
    first, last = (int(x) for x in args.configs.split(":"))
    data = LabelDataset(args.labels)
    idx = np.arange(first, min(last, len(data)))
    rates = data.success_rate[idx]
    out = {"labels": args.labels, "configs": f"{first}:{idx[-1] + 1}", "n_configs": len(idx),
           "oracle": round(float(rates.max(1).mean()), 4),
           "behaviors": {n: round(float(v), 4) for n, v in zip(data.behaviors, rates.mean(0))}, "selectors": {}}
    for ckpt in args.checkpoints:
        model, meta = load_checkpoint(ckpt, task=data.manifest["task"])
        cols = [data.behaviors.index(n) for n in meta["behaviors"]]
        row = evaluate_offline(model, data, idx, np.random.default_rng(0), (2, 5), cols)
        out["selectors"][ckpt] = {k.replace("val_", ""): round(float(v), 4) for k, v in row.items()}
        print(ckpt, json.dumps(out["selectors"][ckpt]), flush=True)
    best = max(out["behaviors"], key=out["behaviors"].get)
    print(f"oracle {out['oracle']}, best behavior on these configs {best} {out['behaviors'][best]}")
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
