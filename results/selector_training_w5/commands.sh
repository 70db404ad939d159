#!/bin/bash
# World 5's grasp selectors, Dex-Net and their executed evaluations (2026-12-24, this project's
# 2-core CPU; times in README.md). Each command resumes when run again. The labels are the
# committed tables' (labels/grasp/*): with them, skip the collections and use --data
# labels/grasp/train-xl labels/grasp/train-everyday after `vglb dataset observe` of each.
set -e
L=data/labels/w5/grasp
V=.venv/bin/vglb
T=out/train
$V collect --task grasp --split train-xl --limit 520 --out $L/train-xl --extra-views 5 --workers 2
$V collect --task grasp --split train-everyday --limit 100 --out $L/train-everyday --extra-views 5 --workers 2
$V collect --task grasp --meshes pybullet_data --size 0.06:0.22 --mass 0.3 --poses 2 --out $L/external --extra-views 5 --workers 2
DATA="$L/train-xl $L/train-everyday"
train() {  # name, flags: 30 epochs on one thread, then the calibration on the held-out meshes
  OMP_NUM_THREADS=1 $V train --task grasp --data $DATA --out $T/w5_$1.pt --epochs 30 --test-data labels/grasp/test --device cpu $2
  OMP_NUM_THREADS=1 $V train --task grasp --calibrate $T/w5_$1.pt --data $DATA --out $T/w5_$1_cal.pt
}
train plain ""                      # shipped: vglb/models/selector_grasp.pt
train cons "--consistency 1.0"      # cons_cal.pt here
train sel2d "--encoder 2d"
train top "--behaviors top"
train table2 "--behaviors table2"
$V train-planner --kind dexnet --out out/planners/dexnet_w5.pt --data data/planners/dexnet_w5 --workers 2  # vglb/models/dexnet_grasp.pt
M="--selector $T/w5_plain_cal.pt --extra cons=$T/w5_cons_cal.pt --selector-2d $T/w5_sel2d_cal.pt --selector-top $T/w5_top_cal.pt
   --extra table2_30=$T/w5_table2_cal.pt --extra shipped_w3=OLD_SELECTOR --policy dexnet=out/planners/dexnet_w5.pt"
# OLD_SELECTOR: the world-3 selector shipped before, `git show 5f21046:vglb/models/selector_grasp.pt > old.pt`
$V evaluate --task grasp --split test $M --labels labels/grasp/test --protocols random,unseen --tries 3 --workers 2 \
  --videos 2 --out out/eval_grasp_test_w5_sel
$V evaluate --task grasp --meshes pybullet_data --size 0.06:0.22 --mass 0.3 --poses 2 --objects pybullet_data $M \
  --labels labels/grasp/external --protocols random,unseen --tries 3 --workers 2 --videos 0 --out out/eval_grasp_external_w5_sel

# Which of plain and consistency ships, decided again on more held-out configs (2026-12-24,
# after the test run above; rule fixed before these labels were collected): the offline selected
# success of the shipped selector (w5_plain_cal.pt) and cons_cal.pt on train-xl's configs 520-699 (180 meshes
# neither trained on); the consistency-trained one replaces the shipped selector if it is higher
# by at least 0.02 (about 4 configs), otherwise the shipped one stays.
$V collect --task grasp --split train-xl --limit 700 --out $L/train-xl700 --reuse $L/train-xl --extra-views 5 --workers 1
.venv/bin/python tools/score_offline.py $L/train-xl700 --configs 520:700 --out results/selector_training_w5/heldout_xl.json \
  vglb/models/selector_grasp.pt results/selector_training_w5/cons_cal.pt
