#!/bin/bash
cd "$(git rev-parse --show-toplevel)"
D="data/labels/w3/push_train data/labels/w3/push_train_xl360"
for n in 615 795; do
  OMP_NUM_THREADS=1 .venv/bin/vglb train --task push --data $D --limit $n --goal-frame --out out/train/push_g${n}_sel3d.pt \
      --epochs 25 --test-data data/labels/w3/push_test > out/logs/push_g${n}_sel3d.log 2>&1 &
done
wait
echo done
