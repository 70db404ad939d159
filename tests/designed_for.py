"""Print test_behaviors.DESIGNED_FOR from a full grasp train label collection: for each
controller, the train configs where it succeeds in 5 of 5 rollouts; of those, the one where
fewest controllers succeed at all, then the lowest catalogue index (the controller's niche).

    .venv/bin/python tests/designed_for.py data/labels/w3/grasp_train
"""
from __future__ import annotations

import sys
from collections import Counter

from vglb.behaviors.base import behavior_names
from vglb.labels.dataset import load_labels
from vglb.objects.catalogue import catalogue


def main(labels: str) -> None:
    configs = catalogue("grasp", "train")
    index = {c.id: i for i, c in enumerate(configs)}
    _, rows = load_labels(labels)
    always = {(r["config_id"], r["behavior"]) for r in rows if r["successes"] == r["rollouts"] == 5}
    solvers = Counter(r["config_id"] for r in rows if r["successes"] > 0)
    for k, name in enumerate(behavior_names("grasp")):
        mine = [cid for cid, b in always if b == name]
        if not mine:
            print(f"    # {k}: {name} succeeds 5 of 5 on no train config")
            continue
        best = min(mine, key=lambda cid: (solvers[cid], index[cid]))
        c = configs[index[best]]
        print(f"    ({k}, {index[best]}),  # {name}: {c.category} yaw {round(c.yaw)}, "
              f"{solvers[best]} controllers succeed there")


if __name__ == "__main__":
    main(sys.argv[1])
