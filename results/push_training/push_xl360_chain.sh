#!/bin/bash
# Rule fixed before any test result: ship whichever of the world-frame and goal-frame selectors
# (both on push train + train-xl 360) has the higher best validation selected success.
cd "$(git rev-parse --show-toplevel)"
while pgrep -f "out/train/push_xl360_sel3d.pt" > /dev/null; do sleep 20; done
D="data/labels/w3/push_train data/labels/w3/push_train_xl360"
OMP_NUM_THREADS=2 .venv/bin/vglb train --task push --calibrate out/train/push_xl360_sel3d.pt --data $D \
    --out out/train/push_xl360c.pt > out/logs/push_xl360c.log 2>&1 || exit 1
OMP_NUM_THREADS=2 .venv/bin/vglb train --task push --data $D --out out/train/push_xl360g_sel3d.pt --epochs 25 --goal-frame \
    --test-data data/labels/w3/push_test > out/logs/push_xl360g_sel3d.log 2>&1 || exit 1
OMP_NUM_THREADS=2 .venv/bin/vglb train --task push --calibrate out/train/push_xl360g_sel3d.pt --data $D \
    --out out/train/push_xl360gc.pt > out/logs/push_xl360gc.log 2>&1 || exit 1
.venv/bin/python - > out/logs/push_choice.txt <<'PY'
from vglb.selector.checkpoint import load_checkpoint
best = {}
for name in ("push_xl360c", "push_xl360gc"):
    _, meta = load_checkpoint(f"out/train/{name}.pt")
    best[name] = max(h["val_selected_success"] for h in meta["history"])
choice = max(best, key=best.get)
other = min(best, key=best.get)
print(best, "ship", choice)
open("out/logs/push_choice", "w").write(f"{choice} {other}\n")
PY
read choice other < out/logs/push_choice
.venv/bin/vglb evaluate --task push --split test --selector out/train/$choice.pt \
    --extra selector_3d_other=out/train/$other.pt --extra selector_3d_shipped=vglb/models/selector_push.pt \
    --labels data/labels/w3/push_test --workers 2 --tries 3 --out out/eval_push_test_xl360 > out/logs/eval_push_test_xl360.log 2>&1
echo done
