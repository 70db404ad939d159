"""The README's per-category grasp tables, before and after a world change: executed success
(oracle, best fixed, 3D selector, views `random`) and why the selector's picks failed, from two
`vglb evaluate --task grasp` output folders.

    .venv/bin/python results/compare_grasp_eval.py results/world2/eval_grasp_test results/eval_grasp_test
"""
from __future__ import annotations

import gzip
import json
import sys
from collections import Counter
from pathlib import Path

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


def main(before: str, after: str) -> None:
    (mb, rb), (ma, ra) = load(Path(before)), load(Path(after))
    cats = sorted(ma["selector_3d"]["per_category"])
    print("| category (configs) | " + " | ".join(f"{m} before | {m} now" for m in METHODS) + " |")
    print("|---|" + "---|" * (2 * len(METHODS)))
    for c in cats:
        n = ma["selector_3d"]["per_category"][c]["n_configs"]
        cells = [f"{mb[m]['per_category'][c]['success_rate']:.2f} | {ma[m]['per_category'][c]['success_rate']:.2f}"
                 for m in METHODS]
        print(f"| {c} ({n}) | " + " | ".join(cells) + " |")
    cells = [f"{mb[m]['success_rate']:.3f} | {ma[m]['success_rate']:.3f}" for m in METHODS]
    print(f"| **all** ({ma['selector_3d']['n_configs']}) | " + " | ".join(cells) + " |")
    print("\n| category | before | now |\n|---|---|---|")
    for c in cats:
        fmt = lambda cnt: ", ".join(f"{k} {v}" for k, v in cnt.most_common()) or "-"  # noqa: E731
        print(f"| {c} | {fmt(rb.get(c, Counter()))} | {fmt(ra.get(c, Counter()))} |")


if __name__ == "__main__":
    main(*sys.argv[1:3])
