#!/bin/bash
# World 5's push selectors and their executed evaluation (2026-12-24, this project's 2-core CPU;
# times and the choice in README.md). Each command resumes when run again. The labels are the
# committed tables' (labels/push/*): with them, skip the collections and use
# --data labels/push/train labels/push/train-xl after `vglb dataset observe` of each (that
# train-xl table has 900 configs: add --limit 975 to the first trainings, which had 360).
set -e
L=data/labels/w5/push
V=.venv/bin/vglb
T=out/train
$V collect --task push --split train --out $L/train --extra-views 5 --workers 2
$V collect --task push --split train-xl --limit 360 --out $L/train-xl --extra-views 5 --workers 2
DATA="$L/train $L/train-xl"
train() {  # name, seed, flags: soft labels, view consistency, 20 epochs on one thread; no test split read
  OMP_NUM_THREADS=1 $V train --task push --data $DATA --out $T/push_w5_$1_s$2.pt --epochs 20 --seed $2 --soft-labels \
    --consistency 1.0 --device cpu $3
}
# The candidates, one flag apart. Rule fixed before they ran: the higher best validation
# selected success (held-out meshes, seed 0) ships; its seed 1 is trained and run beside it.
train world 0 ""
# train goal 0 "--goal-frame"   # the goal frame turned about the seen points' centroid (before ce21e82):
#                               # validation 0.789, but its frame moved with the cameras; retired, see README.md
train goalbox 0 "--goal-frame"  # the goal frame turned about the seen outline's centre (ce21e82)
train goalbox 1 "--goal-frame"  # the second seed of whichever of world / goalbox ships
cp $T/push_w5_goalbox_s0.pt vglb/models/selector_push.pt   # shipped then (the rule above): git show c8e5280:vglb/models/selector_push.pt
cp $T/push_w5_goalbox_s1.pt results/push_training_w5/seed1.pt   # git show c8e5280:results/push_training_w5/seed1.pt
git show c2469cb:vglb/models/selector_push.pt > $T/push_shipped_w3.pt   # the selector shipped before (world 3's labels)
$V evaluate --task push --split test --selector vglb/models/selector_push.pt --extra seed1=results/push_training_w5/seed1.pt \
  --extra world_frame=$T/push_w5_world_s0.pt --extra shipped_w3=$T/push_shipped_w3.pt \
  --policy contextual_3d=vglb/models/dagger_push.pt --policy abstract_3d_image=vglb/models/bc_push.pt \
  --policy abstract_3d_rl=results/push_rl_demos/general_td3_rerun.pt --labels labels/push/test \
  --protocols random,unseen --tries 3 --workers 2 --videos 2 --out out/eval_push_test_w5   # its rows are in the run below

# A larger training set (2026-12-24, after the run above). Rule fixed before it ran: the
# candidate trained on train + the first 720 of train-xl ships over the one above if its
# offline selected success on train-xl's configs 720-899 (180 meshes neither trained on) is
# higher; a tie keeps the one above.
$V collect --task push --split train-xl --limit 900 --out $L/train-xl900 --reuse $L/train-xl --extra-views 5 --workers 2
OMP_NUM_THREADS=1 $V train --task push --data $L/train $L/train-xl900 --limit 1335 --out $T/push_w5_xl720_s0.pt --epochs 20 \
  --seed 0 --soft-labels --consistency 1.0 --goal-frame --device cpu   # 1335: the 615 of train, the first 720 of train-xl
.venv/bin/python tools/score_offline.py $L/train-xl900 --configs 720:900 --out results/push_training_w5/heldout_xl.json \
  $T/push_w5_goalbox_s0.pt $T/push_w5_xl720_s0.pt   # run again after seed 1, with every candidate (heldout_xl.json)
# Higher (0.692 against 0.666; heldout_xl.json): it ships, its seed 1 beside it, and the test run again with every row
OMP_NUM_THREADS=2 $V train --task push --data $L/train $L/train-xl900 --limit 1335 --out $T/push_w5_xl720_s1.pt --epochs 20 \
  --seed 1 --soft-labels --consistency 1.0 --goal-frame --device cpu
cp $T/push_w5_xl720_s0.pt vglb/models/selector_push.pt
cp $T/push_w5_xl720_s1.pt results/push_training_w5/seed1.pt
$V evaluate --task push --split test --selector vglb/models/selector_push.pt --extra seed1=results/push_training_w5/seed1.pt \
  --extra xl360=$T/push_w5_goalbox_s0.pt --extra xl360_seed1=$T/push_w5_goalbox_s1.pt \
  --extra world_frame=$T/push_w5_world_s0.pt --extra shipped_w3=$T/push_shipped_w3.pt \
  --policy contextual_3d=vglb/models/dagger_push.pt --policy abstract_3d_image=vglb/models/bc_push.pt \
  --policy abstract_3d_rl=results/push_rl_demos/general_td3_rerun.pt --labels labels/push/test \
  --protocols random,unseen --tries 3 --workers 2 --videos 2 --out out/eval_push_test_w5_xl720   # results/eval_push_test_w5
