"""The README's per-category grasp tables, before and after a world change: executed success
(oracle, best fixed, 3D selector, views `random`) and why the selector's picks failed, from
`vglb evaluate --task grasp` output folders, oldest first.

    .venv/bin/python results/compare_grasp_eval.py results/world1/eval_grasp_test \
        results/world2/eval_grasp_test results/eval_grasp_test
"""
from __future__ import annotations

import gzip
import json
import sys
from collections import Counter
from pathlib import Path

from vglb.world import WORLD_VERSION

METHODS = ("oracle", "best_fixed", "selector_3d")


def load(folder: Path, protocol: str = "random") -> tuple[dict, dict]:
    """(results.json's methods for `protocol`, {category: Counter of the selector's failure reasons})."""
    results = json.loads((folder / "results.json").read_text())
    methods = results["protocols"][protocol]["methods"]
    reasons: dict = {}
    with gzip.open(folder / "records.jsonl.gz", "rt") as f:
        for line in f:
            r = json.loads(line)
            if r["protocol"] != protocol:
                continue
            pick = r["methods"]["selector_3d"]
            if not pick["success"]:
                reasons.setdefault(r["category"], Counter())[pick["reason"]] += 1
    return methods, reasons


def main(folders: list[str]) -> None:
    """One column per folder: results/worldN/... is world N's, any other the current world's."""
    runs = [load(Path(f)) for f in folders]
    names = [f"world {Path(f).parent.name[5:]}" if Path(f).parent.name.startswith("world")
             else f"world {WORLD_VERSION}" for f in folders]
    last = runs[-1][0]
    cats = sorted(last["selector_3d"]["per_category"])
    print("| category (configs) | " + " | ".join(f"{label} {n}" for label in ("oracle", "best fixed", "3D selector")
                                               for n in names) + " |")
    print("|---|" + "---|" * (len(METHODS) * len(runs)))
    for c in cats:
        n = last["selector_3d"]["per_category"][c]["n_configs"]
        cells = [f"{r[0][m]['per_category'][c]['success_rate']:.2f}" for m in METHODS for r in runs]
        print(f"| {c} ({n}) | " + " | ".join(cells) + " |")
    cells = [f"{r[0][m]['success_rate']:.3f}" for m in METHODS for r in runs]
    print(f"| **all** ({last['selector_3d']['n_configs']}) | " + " | ".join(cells) + " |")
    print("\n| category | " + " | ".join(names) + " |\n|---|" + "---|" * len(runs))
    fmt = lambda cnt: ", ".join(f"{k} {v}" for k, v in cnt.most_common()) or "-"  # noqa: E731
    for c in cats:
        print(f"| {c} | " + " | ".join(fmt(r[1].get(c, Counter())) for r in runs) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
