#!/bin/bash
# The transport selectors and their executed evaluation on the every-fourth-kind split
# (2026-12-20), run after the two label collections:
#   vglb collect --task transport --split train --repeats 3 --heuristics --workers 2 --out data/labels/transport_train
#   vglb collect --task transport --split test --repeats 3 --heuristics --workers 2 --out data/labels/transport_test
# The 3D selector is trained twice (hard labels, success rates as soft labels); the one with the
# higher held-out-kind validation success (train labels only; a tie keeps hard labels) is the one
# evaluated, a rule fixed before any test result. (Run first on labels whose "wider than the
# stroke" heuristic measured the whole object, and before the fix to pours on a state observed
# once: those runs are in docs/transport.md. The labels were then collected again with
# `--reuse` of those, and this chain run again. 2026-12-21: the labels collected again by
# `--reuse` after the top grasps' palm clearance and the side pours' pre-roll, and this chain
# run a fourth time; then after the front-left side pour's carry turn, by `--reuse` again, a
# fifth: the results in this folder.)
set -euo pipefail
V=.venv/bin/vglb
# The evaluation refuses an --out that holds another run: say so before 15 min of training.
if [ -e out/eval_transport_test ]; then echo "chain.sh: move out/eval_transport_test aside first" >&2; exit 1; fi
$V train --task transport --data data/labels/transport_train --out out/selector_transport_hard.pt --epochs 60 --device cpu
$V train --task transport --data data/labels/transport_train --out out/selector_transport_soft.pt --epochs 60 --device cpu --soft-labels
$V train --task transport --data data/labels/transport_train --out out/selector_transport_2d.pt --epochs 60 --device cpu --encoder 2d
best=$(.venv/bin/python - <<'PY'
import torch
v = {}
for k in ("hard", "soft"):
    h = torch.load(f"out/selector_transport_{k}.pt", map_location="cpu", weights_only=False)["history"]
    v[k] = max(r["val_selected_success"] for r in h)
    print(k, v[k], file=__import__("sys").stderr)
print("soft" if v["soft"] > v["hard"] else "hard")
PY
)
echo "chosen on validation: $best"
cp out/selector_transport_$best.pt out/selector_transport.pt
$V evaluate --task transport --split test --selector out/selector_transport.pt --selector-2d out/selector_transport_2d.pt \
    --labels data/labels/transport_test --train-labels data/labels/transport_train --out out/eval_transport_test \
    --videos 4 --workers 2
